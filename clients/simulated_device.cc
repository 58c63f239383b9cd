#include "clients/simulated_device.h"

#include <algorithm>

namespace hapfem::client {

SimulatedDeviceSettings SimulatedOmegaSettings() {
  SimulatedDeviceSettings s;
  s.info = {"simulated omega.x", 12.0, 5000.0, 20.0};
  s.mass_kg = 0.3;
  s.damping_n_s_per_m = 1.0;
  return s;
}

SimulatedDevice::SimulatedDevice(const SimulatedDeviceSettings& settings,
                                 const Eigen::Vector3d& start_m)
    : s_(settings), x_(start_m), hand_target_(start_m) {
  s_.substeps = std::max(1, s_.substeps);
}

DeviceState SimulatedDevice::Read() {
  DeviceState d;
  d.position_m = x_;
  d.velocity_m_per_s = v_;
  return d;
}

void SimulatedDevice::Command(const Eigen::Vector3d& force_n) {
  // Semi-implicit Euler over the servo period, the force held (a zero-order hold, as motors).
  const double h = s_.servo_period_s / s_.substeps;
  for (int k = 0; k < s_.substeps; ++k) {
    const Eigen::Vector3d hand =
        s_.hand_stiffness_n_per_m * (hand_target_ - x_) - s_.hand_damping_n_s_per_m * v_;
    v_ += h * (force_n + hand - s_.damping_n_s_per_m * v_) / s_.mass_kg;
    energy_j_ += force_n.dot(v_) * h;
    x_ += h * v_;
  }
}

}  // namespace hapfem::client
