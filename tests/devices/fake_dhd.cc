// A stand-in for Force Dimension's libdhd.so, for testing the dhd device plugin where no SDK
// and no device can be: the same C entry points, units (m, m/s, N) and calling pattern (open,
// forces off until dhdEnableForce, one dhdSetForceAndTorque per servo tick), on a simulated
// omega.x held by a scripted hand (clients/simulated_device.h, clients/probe_motion.h): a
// poke from 8 cm down to 5 cm above x = 0.1 m, every 3 s, the device frame the scene's.
// Environment: HAPFEM_FAKE_DHD_NO_DEVICE=1, dhdOpen finds none; HAPFEM_FAKE_DHD_LOST_AFTER=N,
// the device is unplugged after N position reads; HAPFEM_FAKE_DHD_BUTTONS=MASK, the buttons
// held (bit b: button b) all the time.
#include <cstdlib>
#include <memory>
#include <string>

#include "clients/simulated_device.h"
#include "fake_hand.h"

namespace {

using hapfem::client::ProbeMotion;
using hapfem::client::SimulatedDevice;
using hapfem::client::SimulatedDeviceSettings;

using hapfem::testing::kFakeServoPeriodS;

struct FakeDevice {
  FakeDevice() : motion(hapfem::client::DeviceHandPoke()), device(Settings(), motion.At(0.0)) {}
  static SimulatedDeviceSettings Settings() {
    SimulatedDeviceSettings s = hapfem::client::SimulatedOmegaSettings();
    s.info.name = "omega.3";
    s.servo_period_s = kFakeServoPeriodS;
    return s;
  }
  ProbeMotion motion;
  SimulatedDevice device;
  double t_s = 0;
  bool forces_enabled = false;
  long reads = 0;
};

std::unique_ptr<FakeDevice> fake;
std::string last_error = "no error";

long LostAfter() {
  const char* n = std::getenv("HAPFEM_FAKE_DHD_LOST_AFTER");
  return n != nullptr ? std::atol(n) : -1;
}

bool Present(char id) {
  if (!fake || id > 0) {
    last_error = "no device open";
    return false;
  }
  const long after = LostAfter();
  if (after >= 0 && fake->reads > after) {
    last_error = "device disconnected";
    return false;
  }
  return true;
}

}  // namespace

#define FAKE_DHD_API extern "C" __attribute__((visibility("default")))

FAKE_DHD_API int dhdOpen() {
  if (std::getenv("HAPFEM_FAKE_DHD_NO_DEVICE") != nullptr) {
    last_error = "no device found";
    return -1;
  }
  fake = std::make_unique<FakeDevice>();
  return 0;
}

FAKE_DHD_API int dhdClose(char) {
  fake.reset();
  return 0;
}

FAKE_DHD_API int dhdEnableForce(unsigned char on, char id) {
  if (!Present(id)) return -1;
  fake->forces_enabled = on != 0;
  return 0;
}

FAKE_DHD_API int dhdGetPosition(double* px, double* py, double* pz, char id) {
  if (!Present(id)) return -1;
  ++fake->reads;
  const Eigen::Vector3d p = fake->device.Read().position_m;
  *px = p.x();
  *py = p.y();
  *pz = p.z();
  return 0;
}

FAKE_DHD_API int dhdGetLinearVelocity(double* vx, double* vy, double* vz, char id) {
  if (!Present(id)) return -1;
  const Eigen::Vector3d v = fake->device.Read().velocity_m_per_s;
  *vx = v.x();
  *vy = v.y();
  *vz = v.z();
  return 0;
}

FAKE_DHD_API int dhdGetOrientationFrame(double matrix[3][3], char id) {
  if (!Present(id)) return -1;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) matrix[r][c] = r == c ? 1.0 : 0.0;
  return 0;
}

FAKE_DHD_API int dhdGetButton(int index, char id) {
  if (!Present(id)) return -1;
  return hapfem::testing::HeldButtons("HAPFEM_FAKE_DHD_BUTTONS") >> index & 1;
}

FAKE_DHD_API int dhdSetForceAndTorque(double fx, double fy, double fz, double, double, double,
                                      char id) {
  if (!Present(id)) return -1;
  // The hand moves on with the servo tick; the force acts only once forces are enabled.
  fake->t_s += kFakeServoPeriodS;
  fake->device.set_hand_target(fake->motion.At(fake->t_s));
  const Eigen::Vector3d f =
      fake->forces_enabled ? Eigen::Vector3d(fx, fy, fz) : Eigen::Vector3d::Zero();
  fake->device.Command(f);
  return 0;
}

FAKE_DHD_API const char* dhdErrorGetLastStr() { return last_error.c_str(); }

FAKE_DHD_API const char* dhdGetSystemName(char id) { return Present(id) ? "omega.3" : nullptr; }
