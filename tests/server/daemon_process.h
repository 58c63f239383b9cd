#pragma once
// The real hapfemd for integration tests: writes a config to a temporary folder, starts the
// daemon on 127.0.0.1 with any free UDP and HTTP port, reads the ports from its log, and stops
// it with a signal. Every wait is bounded.

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hapfem::server::testing {

class DaemonProcess {
 public:
  /// Starts hapfemd with `config_text` (ports are set to 0 by the caller's text or here).
  /// Fails the test (and leaves running() false) if it does not report its ports in 30 s.
  enum class Start { kExpectRunning, kExpectFailure };
  /// @param udp_port the UDP port to bind (0: any free one).
  explicit DaemonProcess(const std::string& config_text, Start expect = Start::kExpectRunning,
                         uint16_t udp_port = 0);
  ~DaemonProcess();  // SIGKILL if still running

  bool running() const { return pid_ > 0; }
  /// The process id while running (for /proc/<pid>: memory and descriptors).
  pid_t pid() const { return pid_; }
  /// The exit status of a daemon that stopped (-1 while running).
  int exit_status() const { return exit_status_; }
  uint16_t udp_port() const { return udp_port_; }
  uint16_t http_port() const { return http_port_; }
  const std::filesystem::path& directory() const { return directory_; }

  /// Sends a signal; then WaitForExit.
  void Signal(int signal);
  /// Waits up to timeout_ms for the process to exit, reading its log meanwhile. @returns its exit
  /// status, or -1 on timeout.
  int WaitForExit(int timeout_ms);
  /// Everything the daemon wrote to stderr so far (reads what is pending).
  const std::string& ReadLog();
  /// Bytes of the log waiting in the pipe, not read yet; and what the pipe holds at most.
  size_t UnreadLogBytes() const;
  size_t LogPipeCapacity() const;

 private:
  std::filesystem::path directory_;
  pid_t pid_ = -1;
  int log_fd_ = -1;
  std::string log_;
  uint16_t udp_port_ = 0, http_port_ = 0;
  int exit_status_ = -1;
};

/// A daemon config: the daemon sections given, on any free ports, with the small test beam.
std::string DaemonConfigText(const std::string& daemon_sections);
/// The same with the shipped organ (configs/organ.toml, its files named by absolute paths): a
/// soft body under gravity with a visual surface.
std::string OrganDaemonConfigText();

/// Runs hapfemd with the arguments until it exits (bounded by timeout_ms, then killed).
/// @returns its exit status (-1 on timeout) and its output in *output.
int RunHapfemd(const std::vector<std::string>& arguments, int timeout_ms, std::string* output);
/// The same for any program (its path and arguments), stdout and stderr both in *output.
int RunProgram(const std::string& path, const std::vector<std::string>& arguments, int timeout_ms,
               std::string* output);

/// A UDP socket bound to 127.0.0.1 on a free port (*port), for a peer that never answers or
/// a far side of the tests' own; -1 (and a test failure) if it cannot be made. Close it.
int BindLoopbackUdp(uint16_t* port);

/// GET path from 127.0.0.1:port; returns status line + body ("" on failure). Bounded: 5 s.
std::string HttpGet(uint16_t port, const std::string& path);

}  // namespace hapfem::server::testing
