#pragma once
// The device side of a haptic client (docs/CLIENTS.md, "Plugging in a device"): what
// hapfem-device's servo loop needs of a haptic device. A driver implements HapticDevice:
// Read() once per servo tick, then Command() with the force for that tick. Both are called
// from the servo thread only, at the servo rate, and must not block for long (a vendor SDK's
// own servo callback can call them instead of hapfem-device's loop).

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hapfem::client {

/// What the device can render (sent to the server in the Hello; the server clamps to it).
struct DeviceInfo {
  std::string name;
  double max_force_n = 3.3;
  double max_stiffness_n_per_m = 400.0;
  double max_damping_n_s_per_m = 2.0;
};

/// The device's end effector this servo tick, world frame (the driver maps its workspace).
struct DeviceState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_per_s = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  uint32_t buttons = 0;

  /// True while button `button` (0..31) is held; false for -1 (no button).
  bool Holds(int button) const { return button >= 0 && (buttons >> button & 1u); }
};

class HapticDevice {
 public:
  virtual ~HapticDevice() = default;
  virtual DeviceInfo info() const = 0;
  /// The state for this servo tick.
  virtual DeviceState Read() = 0;
  /// The force to render until the next tick, N, world frame (already within the limits).
  virtual void Command(const Eigen::Vector3d& force_n) = 0;
  /// False once the device is gone (unplugged, an SDK error): the servo loop stops then.
  virtual bool ok() const { return true; }
  /// Why it is gone ("" while ok()).
  virtual std::string error() const { return {}; }
};

}  // namespace hapfem::client
