#pragma once
// A simulated haptic device, so that a haptic client runs anywhere: a point mass with the
// mechanism's damping, held by a hand — a spring-damper pulling it towards a target the caller
// moves (a scripted hand) — integrated over each servo period in substeps under the commanded
// force. It counts the work the commanded force did on it (a passive rendering does none
// net). Used by hapfem-device and by the haptic benchmark (bench/haptics).

#include "clients/haptic_device.h"

namespace hapfem::client {

struct SimulatedDeviceSettings {
  DeviceInfo info{"simulated Touch", 3.3, 400.0, 2.0};
  double mass_kg = 0.05;           // a Touch-like stylus (assumed)
  double damping_n_s_per_m = 0.2;  // the mechanism's own
  double hand_stiffness_n_per_m = 300.0, hand_damping_n_s_per_m = 2.0;
  double servo_period_s = 1e-3;  // each Command integrates this long
  int substeps = 10;
};

/// The simulated omega.x (docs/HAPTICS.md): the default settings (a Touch) with a Force
/// Dimension omega.x's limits and a heavier, more damped mechanism (assumed figures).
SimulatedDeviceSettings SimulatedOmegaSettings();

class SimulatedDevice final : public HapticDevice {
 public:
  SimulatedDevice(const SimulatedDeviceSettings& settings, const Eigen::Vector3d& start_m);

  DeviceInfo info() const override { return s_.info; }
  DeviceState Read() override;
  void Command(const Eigen::Vector3d& force_n) override;

  /// Where the hand pulls the device to (move it every tick for a scripted hand).
  void set_hand_target(const Eigen::Vector3d& target_m) { hand_target_ = target_m; }
  /// Work of the commanded forces on the device so far, J.
  double energy_j() const { return energy_j_; }
  const Eigen::Vector3d& position() const { return x_; }

 private:
  SimulatedDeviceSettings s_;
  Eigen::Vector3d x_, v_ = Eigen::Vector3d::Zero(), hand_target_;
  double energy_j_ = 0.0;
};

}  // namespace hapfem::client
