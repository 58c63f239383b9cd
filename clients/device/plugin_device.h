#pragma once
// A haptic device behind a device plugin (hapfem/hapfem_device_plugin.h), loaded by name with
// dlopen: libhapfem-device-<name>.so, looked for in $HAPFEM_DEVICE_PLUGIN_PATH (folders
// separated by ':'), then beside hapfem-device (the build tree), then in the installed plugin
// folder (HAPFEM_DEVICE_PLUGINS_FROM_BIN, relative to the program). Linux (dlopen).

#include <memory>
#include <optional>
#include <string>

#include <hapfem/hapfem_device_plugin.h>

#include "clients/haptic_device.h"

namespace hapfem::client {

class PluginDevice final : public HapticDevice {
 public:
  /// Loads the plugin `name` and opens its device with `options`.
  /// @throws std::runtime_error with one line naming the plugin (or library) and what failed.
  PluginDevice(const std::string& name, const std::string& options);
  ~PluginDevice() override;
  PluginDevice(const PluginDevice&) = delete;
  PluginDevice& operator=(const PluginDevice&) = delete;

  DeviceInfo info() const override { return info_; }
  /// Servo thread. A failed read leaves the last state and makes ok() false.
  DeviceState Read() override;
  /// Servo thread. A failed write makes ok() false.
  void Command(const Eigen::Vector3d& force_n) override;
  bool ok() const override { return error_.empty(); }
  std::string error() const override { return error_; }

  /// The state the last Read() returned.
  const DeviceState& last_state() const { return last_; }
  /// Simulated devices: moves the hand that holds it; false on a real device.
  bool SimulateHand(const Eigen::Vector3d& target_m);
  /// Simulated devices: the work the commanded forces did on it, J; nullopt on a real device.
  std::optional<double> work_j() const;

 private:
  void* library_ = nullptr;
  const hapfem_device_plugin* plugin_ = nullptr;
  hapfem_device* device_ = nullptr;
  DeviceInfo info_;
  DeviceState last_;
  std::string name_, error_;
};

}  // namespace hapfem::client
