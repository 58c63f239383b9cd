// The simulated devices as device plugins (hapfem_device_plugin.h): libhapfem-device-sim-touch.so
// and libhapfem-device-sim-omega.so, both from this file (HAPFEM_SIM_DEVICE names the preset).
// Each wraps client::SimulatedDevice: a point mass held by a scripted hand (simulate_hand),
// counting the work the written forces do on it (work_j).
#include <hapfem/hapfem_device_plugin.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>

#include "clients/simulated_device.h"

struct hapfem_device {
  explicit hapfem_device(const hapfem::client::SimulatedDeviceSettings& s)
      : device(s, Eigen::Vector3d::Zero()), settings(s) {}
  hapfem::client::SimulatedDevice device;
  hapfem::client::SimulatedDeviceSettings settings;
  bool held = false;  // the hand has taken hold of it (where its first target is)
};

namespace {

using hapfem::client::SimulatedDeviceSettings;

// The presets: a 3D Systems Touch (the default settings) and a Force Dimension omega.x.
SimulatedDeviceSettings Preset() {
  return std::strcmp(HAPFEM_SIM_DEVICE, "sim-omega") == 0 ? hapfem::client::SimulatedOmegaSettings()
                                                          : SimulatedDeviceSettings{};
}

hapfem_device* Open(const char* options, char* error, size_t error_size) {
  SimulatedDeviceSettings s = Preset();
  // Options: "rate=HZ", the servo rate each write integrates over (hapfem-device passes it).
  double rate_hz = 1000.0;
  if (options != nullptr && std::sscanf(options, "rate=%lf", &rate_hz) == 1 && rate_hz > 0)
    s.servo_period_s = 1.0 / rate_hz;
  hapfem_device* device = new (std::nothrow) hapfem_device(s);
  if (device == nullptr) std::snprintf(error, error_size, "%s: out of memory", HAPFEM_SIM_DEVICE);
  return device;
}

void Close(hapfem_device* device) { delete device; }

int Limits(hapfem_device* device, hapfem_device_limits* limits) {
  const hapfem::client::DeviceInfo& info = device->settings.info;
  *limits = hapfem_device_limits{};
  limits->max_force_n = info.max_force_n;
  limits->max_stiffness_n_per_m = info.max_stiffness_n_per_m;
  limits->max_damping_n_s_per_m = info.max_damping_n_s_per_m;
  for (int i = 0; i < 3; ++i) {  // a simulated hand reaches anywhere
    limits->workspace_min_m[i] = -10.0;
    limits->workspace_max_m[i] = 10.0;
  }
  std::snprintf(limits->name, sizeof limits->name, "%s", info.name.c_str());
  return HAPFEM_DEVICE_OK;
}

int Read(hapfem_device* device, hapfem_device_state* state) {
  const hapfem::client::DeviceState s = device->device.Read();
  for (int i = 0; i < 3; ++i) {
    state->position_m[i] = s.position_m[i];
    state->velocity_m_per_s[i] = s.velocity_m_per_s[i];
  }
  state->orientation[0] = s.orientation.w();
  state->orientation[1] = s.orientation.x();
  state->orientation[2] = s.orientation.y();
  state->orientation[3] = s.orientation.z();
  state->buttons = s.buttons;
  return HAPFEM_DEVICE_OK;
}

int Write(hapfem_device* device, const double force_n[3], const double*) {
  device->device.Command(Eigen::Vector3d(force_n[0], force_n[1], force_n[2]));
  return HAPFEM_DEVICE_OK;
}

const char* LastError(hapfem_device*) { return ""; }

int SimulateHand(hapfem_device* device, const double target_m[3]) {
  const Eigen::Vector3d target(target_m[0], target_m[1], target_m[2]);
  if (!device->held) {  // the hand picks the device up where its script starts
    device->device = hapfem::client::SimulatedDevice(device->settings, target);
    device->held = true;
  }
  device->device.set_hand_target(target);
  return HAPFEM_DEVICE_OK;
}

double WorkJ(hapfem_device* device) { return device->device.energy_j(); }

const hapfem_device_plugin kPlugin = {HAPFEM_DEVICE_PLUGIN_ABI,
                                      sizeof(hapfem_device_plugin),
                                      HAPFEM_SIM_DEVICE,
                                      Open,
                                      Close,
                                      Limits,
                                      Read,
                                      Write,
                                      LastError,
                                      SimulateHand,
                                      WorkJ};

}  // namespace

HAPFEM_DEVICE_PLUGIN_EXPORT(kPlugin)
