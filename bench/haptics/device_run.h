#pragma once
// A simulated haptic device against the simulation across a simulated network (issue 7's
// stability proof): a point mass with damping, held by a hand (a spring-damper pulling it
// towards a scripted target: above the body, 10 mm into it, held, and out again), rendering
// at its own 1 kHz servo rate from the contact models (clients/contact_renderer), with poses
// and models each delayed by `delay_ticks` on their way.

#include <string>

#include "bench/haptics/haptic_rig.h"
#include "clients/simulated_device.h"

namespace hapfem::haptics {

/// A simulated device (its mechanism and limits) and its short name in the JSON.
struct DeviceModel {
  std::string name;
  client::SimulatedDeviceSettings device;
};

/// How the device side renders: the newest force alone (a zero-order hold), the local model
/// F0 + K dx, or the local model with the time-domain passivity controller (the default).
enum class Rendering { kForce, kModel, kModelPassivity };
const char* ToString(Rendering rendering);

struct DeviceRunSettings {
  int delay_ticks = 0;            // one way, each direction (round trip 2x), ms at 1 kHz
  double coupling_n_per_m = 400;  // k_c of the proxy (the server's, capped by the device)
  Rendering rendering = Rendering::kModelPassivity;
  double x_m = 0.3, y_m = 0.0;  // where the hand presses
  double radius_m = 0.01;
  double press_depth_m = 0.01;  // hand target below the surface at the hold
};

struct DeviceRunResult {
  double energy_j = 0;      // work of the rendered force on the device over the run
  double hold_swing_m = 0;  // peak-to-peak of the device's height over the last 300 ms of the hold
  double max_force_n = 0;   // rendered
  double hold_force_n = 0;  // rendered, mean over the last 300 ms of the hold
  double dissipated_j = 0;  // taken out by the passivity controller's damper
  bool finite = true;
  /// Passive (energy <= 1 uJ: rounding of the integration), settled (swing < 0.5 mm), finite.
  bool stable() const { return finite && energy_j <= 1e-6 && hold_swing_m < 5e-4; }
};

/// Runs the script (2.5 s) on `rig`, whose body has settled without a probe.
DeviceRunResult RunDevice(HapticRig* rig, const DeviceModel& device,
                          const DeviceRunSettings& settings);

}  // namespace hapfem::haptics
