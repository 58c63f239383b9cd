#pragma once
// A haptic device placed in the scene (docs/CLIENTS.md, "A device's workspace"): its frame
// mapped to the world by a scale, a rotation and an offset, its forces scaled back, and a
// clutch (indexing, as CHAI3D and SOFA offer it): while the clutch button is held the device
// moves and the probe does not; on release the probe goes on from where it stayed. The servo
// loop, its renderer and the server see only the world.

#include <cstdint>
#include <string>

#include "clients/haptic_device.h"

namespace hapfem::client {

/// x_world = offset + scale * rotation * x_device; F_device = force_scale * rotation^-1 F_world.
struct WorkspaceMapping {
  double scale = 1.0;  // world metres per device metre, > 0
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // device frame -> world
  double force_scale = 1.0;  // device newtons per world newton, > 0
  int clutch_button = -1;    // the button (0..31) that clutches, -1: none
  int grasp_button = -1;     // the button that grasps (BridgeSettings::grasp_button), -1: none
};

class MappedDevice final : public HapticDevice {
 public:
  /// `device` must outlive this.
  MappedDevice(HapticDevice* device, const WorkspaceMapping& mapping);

  /// The device's limits in world units: force / force_scale, stiffness and damping /
  /// (force_scale * scale), so that what reaches the device is within its own.
  DeviceInfo info() const override;
  /// Servo thread, realtime-safe: the device's state in the world; while clutched, the probe's
  /// held position at zero velocity.
  DeviceState Read() override;
  /// Servo thread, realtime-safe: the world force in the device's frame; zero while clutched.
  void Command(const Eigen::Vector3d& force_n) override;
  bool ok() const override { return device_->ok(); }
  std::string error() const override { return device_->error(); }

  /// A world point in the device's frame (where a simulated device's hand aims).
  Eigen::Vector3d ToDevice(const Eigen::Vector3d& world_m) const;
  /// True while the clutch button is held (as of the last Read()).
  bool clutched() const { return clutched_; }
  /// The world state the last Read() returned.
  const DeviceState& last_state() const { return last_; }
  const WorkspaceMapping& mapping() const { return mapping_; }

 private:
  Eigen::Vector3d ToWorld(const Eigen::Vector3d& device_m) const;

  HapticDevice* device_;
  WorkspaceMapping mapping_;
  bool clutched_ = false, has_read_ = false;
  Eigen::Vector3d held_m_ = Eigen::Vector3d::Zero();  // the probe's position while clutched
  DeviceState last_;
};

}  // namespace hapfem::client
