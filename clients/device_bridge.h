#pragma once
// The device bridge's servo loop (hapfem-device, docs/CLIENTS.md; a driver's program can run
// it too): at the servo rate, read the device, send its
// pose to hapfemd, take the newest contact model the network thread holds, render the force
// from it (clients/contact_renderer) and command it. The network never blocks the loop: the
// pose goes out from this thread in one send, the model is a copy of the newest one.

#include <cstdint>
#include <functional>
#include <string>

#include "clients/client.h"
#include "clients/contact_renderer.h"
#include "clients/haptic_device.h"

namespace hapfem::client {

struct BridgeSettings {
  double servo_rate_hz = 1000.0;
  double pose_rate_hz = 1000.0;  // poses sent, at most the servo rate
  double duration_s = 5.0;
  RendererSettings renderer;  // its limits (force, stiffness, damping) are set from the device's
  int grasp_button = -1;      // the button (0..31) that grasps while held, -1: none
};

struct BridgeResult {
  uint64_t servo_ticks = 0;
  uint64_t late_ticks = 0;  // began more than one period after their time
  uint64_t poses_sent = 0;
  uint64_t models_used = 0;       // contact models handed to the renderer
  uint64_t grasped_models = 0;    // of them, those that held the surface (Grasping)
  double max_force_n = 0;         // rendered
  double max_force_change_n = 0;  // rendered, from one tick to the next
  double measured_work_j = 0;     // each tick's force . the device's move until the next read, J
  double dissipated_j = 0;        // taken out by the renderer's passivity controller, J
  std::string device_error;       // why the loop stopped early: the device went away
};

/// Runs the loop for the settings' duration, or until the device is gone (!device->ok(): it is
/// commanded zero, the loop ends with device_error; the server then ramps its force down as
/// the poses stop). `every_tick(t_s)` runs first in each tick (a scripted hand moves the
/// simulated device's target there).
BridgeResult RunBridge(HapticDevice* device, Client* client, const BridgeSettings& settings,
                       const std::function<void(double t_s)>& every_tick);

}  // namespace hapfem::client
