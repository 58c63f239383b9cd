#pragma once
// hapfem-device as a process of its own, for tests that kill a client (SIGKILL: no goodbye,
// as a crash or a pulled cable leaves the server). Its output goes to /dev/null.

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace hapfem::reliability {

class SpawnedDevice {
 public:
  /// Starts hapfem-device --port `port` with `arguments` after it. running() says if it did.
  SpawnedDevice(uint16_t port, const std::vector<std::string>& arguments);
  ~SpawnedDevice();  // Kill()
  SpawnedDevice(const SpawnedDevice&) = delete;
  SpawnedDevice& operator=(const SpawnedDevice&) = delete;

  bool running() const { return pid_ > 0; }
  /// SIGKILL, and waits for it.
  void Kill();

 private:
  pid_t pid_ = -1;
};

}  // namespace hapfem::reliability
