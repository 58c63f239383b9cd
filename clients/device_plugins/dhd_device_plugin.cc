// Force Dimension devices (omega.x, sigma.x, delta.x, lambda.x) through the DHD SDK, as a
// device plugin: libhapfem-device-dhd.so. The SDK's libdhd.so is loaded when the device is
// opened (dlopen, symbols by dlsym), so nothing of the SDK is needed to build hapfem. Units are
// the SDK's own: metres, m/s, newtons, N m; the device frame is the SDK's.
//   hapfem-device --device dhd[:max_force=12,max_stiffness=5000,max_damping=20]
#include <hapfem/hapfem_device_plugin.h>

#include <Eigen/Geometry>

#include <cstdio>
#include <cstring>
#include <new>
#include <string>

#include "clients/device_plugins/sdk_library.h"

namespace {

using hapfem::device_plugins::OpenSdk;
using hapfem::device_plugins::Resolve;

// The SDK's C entry points (dhdc.h); the trailing char is the device ID, -1 for the default.
struct Dhd {
  int (*open)();
  int (*close)(char);
  int (*get_position)(double*, double*, double*, char);
  int (*get_linear_velocity)(double*, double*, double*, char);
  int (*get_orientation_frame)(double[3][3], char);
  int (*set_force_and_torque)(double, double, double, double, double, double, char);
  int (*get_button)(int, char);
  int (*enable_force)(unsigned char, char);
  const char* (*error_get_last_str)();
  const char* (*get_system_name)(char);
};

constexpr const char* kLibrary = "libdhd.so";
constexpr int kButtons = 4;  // the buttons read into hapfem_device_state.buttons

}  // namespace

struct hapfem_device {
  void* library = nullptr;
  Dhd dhd{};
  char id = -1;
  hapfem_device_limits limits{};
  std::string error;
};

namespace {

hapfem_device* Open(const char* options, char* error, size_t error_size) {
  hapfem_device* d = new (std::nothrow) hapfem_device;
  if (d == nullptr) return nullptr;
  const auto fail = [&](const std::string& why) -> hapfem_device* {
    std::snprintf(error, error_size, "%s", why.c_str());
    if (d->library != nullptr) dlclose(d->library);
    delete d;
    return nullptr;
  };
  std::string why;
  d->library = OpenSdk(
      "dhd", kLibrary,
      "install Force Dimension's SDK and put its lib/release folder on LD_LIBRARY_PATH", &why);
  if (d->library == nullptr) return fail(why);
  std::string missing;
  Dhd& s = d->dhd;
  if (!Resolve(d->library, "dhdOpen", &s.open, &missing) ||
      !Resolve(d->library, "dhdClose", &s.close, &missing) ||
      !Resolve(d->library, "dhdGetPosition", &s.get_position, &missing) ||
      !Resolve(d->library, "dhdGetLinearVelocity", &s.get_linear_velocity, &missing) ||
      !Resolve(d->library, "dhdGetOrientationFrame", &s.get_orientation_frame, &missing) ||
      !Resolve(d->library, "dhdSetForceAndTorque", &s.set_force_and_torque, &missing) ||
      !Resolve(d->library, "dhdGetButton", &s.get_button, &missing) ||
      !Resolve(d->library, "dhdEnableForce", &s.enable_force, &missing) ||
      !Resolve(d->library, "dhdErrorGetLastStr", &s.error_get_last_str, &missing) ||
      !Resolve(d->library, "dhdGetSystemName", &s.get_system_name, &missing)) {
    return fail(std::string("dhd: ") + kLibrary + " has no " + missing + " (not the DHD SDK?)");
  }
  const int id = s.open();
  if (id < 0) return fail(std::string("dhd: dhdOpen: ") + s.error_get_last_str());
  d->id = static_cast<char>(id);
  if (s.enable_force(1, d->id) < 0)
    return fail(std::string("dhd: dhdEnableForce: ") + s.error_get_last_str());

  // What it can render: the omega.x's by default (docs/HAPTICS.md), or the options'.
  hapfem_device_limits& l = d->limits;
  l.max_force_n = 12.0;
  l.max_stiffness_n_per_m = 5000.0;
  l.max_damping_n_s_per_m = 20.0;
  if (options != nullptr) {
    std::string text(options);
    for (size_t at = 0; at < text.size();) {
      const size_t comma = text.find(',', at);
      const std::string item = text.substr(at, comma == std::string::npos ? comma : comma - at);
      double value = 0;
      if (std::sscanf(item.c_str(), "max_force=%lf", &value) == 1)
        l.max_force_n = value;
      else if (std::sscanf(item.c_str(), "max_stiffness=%lf", &value) == 1)
        l.max_stiffness_n_per_m = value;
      else if (std::sscanf(item.c_str(), "max_damping=%lf", &value) == 1)
        l.max_damping_n_s_per_m = value;
      else if (!item.empty())
        return fail("dhd: option " + item + ": max_force=N, max_stiffness=N/m or max_damping=Ns/m");
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
  }
  for (int i = 0; i < 3; ++i) {  // the SDK tells no workspace; an omega.x's is within 0.1 m
    l.workspace_min_m[i] = -0.1;
    l.workspace_max_m[i] = 0.1;
  }
  const char* system = s.get_system_name(d->id);
  std::snprintf(l.name, sizeof l.name, "%s (DHD)", system != nullptr ? system : "unknown");
  return d;
}

void Close(hapfem_device* d) {
  if (d == nullptr) return;
  d->dhd.set_force_and_torque(0, 0, 0, 0, 0, 0, d->id);
  d->dhd.close(d->id);
  dlclose(d->library);
  delete d;
}

int Limits(hapfem_device* d, hapfem_device_limits* limits) {
  *limits = d->limits;
  return HAPFEM_DEVICE_OK;
}

int Lost(hapfem_device* d, const char* call) {
  d->error = std::string(call) + ": " + d->dhd.error_get_last_str();
  return HAPFEM_DEVICE_E_LOST;
}

int Read(hapfem_device* d, hapfem_device_state* state) {
  double* p = state->position_m;
  double* v = state->velocity_m_per_s;
  if (d->dhd.get_position(&p[0], &p[1], &p[2], d->id) < 0) return Lost(d, "dhdGetPosition");
  if (d->dhd.get_linear_velocity(&v[0], &v[1], &v[2], d->id) < 0)
    return Lost(d, "dhdGetLinearVelocity");
  double frame[3][3];
  if (d->dhd.get_orientation_frame(frame, d->id) < 0) return Lost(d, "dhdGetOrientationFrame");
  // Row-major, the end effector's frame in the device's.
  using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  const Eigen::Quaterniond q{Eigen::Matrix3d(Eigen::Map<const RowMajor3d>(&frame[0][0]))};
  state->orientation[0] = q.w();
  state->orientation[1] = q.x();
  state->orientation[2] = q.y();
  state->orientation[3] = q.z();
  state->buttons = 0;
  for (int b = 0; b < kButtons; ++b)
    if (d->dhd.get_button(b, d->id) > 0) state->buttons |= 1u << b;
  return HAPFEM_DEVICE_OK;
}

int Write(hapfem_device* d, const double f[3], const double t[3]) {
  // A positive return (DHD_MOTOR_SATURATED) is a force the device clipped, not an error.
  if (d->dhd.set_force_and_torque(f[0], f[1], f[2], t[0], t[1], t[2], d->id) < 0)
    return Lost(d, "dhdSetForceAndTorque");
  return HAPFEM_DEVICE_OK;
}

const char* LastError(hapfem_device* d) { return d->error.c_str(); }

const hapfem_device_plugin kPlugin = {HAPFEM_DEVICE_PLUGIN_ABI,
                                      sizeof(hapfem_device_plugin),
                                      "dhd",
                                      Open,
                                      Close,
                                      Limits,
                                      Read,
                                      Write,
                                      LastError,
                                      nullptr,
                                      nullptr};

}  // namespace

HAPFEM_DEVICE_PLUGIN_EXPORT(kPlugin)
