// A stand-in for 3D Systems' libHD.so (the OpenHaptics HD API), for testing the openhaptics
// device plugin without the SDK or a device: the same C entry points, enum values and units
// (mm, mm/s, N, N/mm) and calling pattern (hdInitDevice, hdEnable(HD_FORCE_OUTPUT), callbacks
// scheduled with hdScheduleAsynchronous and run by the scheduler's own 1 kHz thread between
// hdStartScheduler and hdStopScheduler, state read and force set inside hdBeginFrame /
// hdEndFrame, errors by hdGetError). The device is a simulated Touch held by a scripted hand
// (clients/simulated_device.h): a poke from 8 cm to 5 cm above x = 0.1 m every 3 s.
// Environment: HAPFEM_FAKE_HD_NO_DEVICE=1, hdInitDevice finds none;
// HAPFEM_FAKE_HD_LOST_AFTER=N, the device is unplugged after N frames;
// HAPFEM_FAKE_HD_BUTTONS=MASK, the buttons held (HD_CURRENT_BUTTONS' bits) all the time.
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "clients/device_plugins/hd_api.h"
#include "clients/simulated_device.h"
#include "fake_hand.h"

namespace {

using namespace hapfem::hd_api;  // NOLINT: the SDK's own names
constexpr double kMillimetresPerMetre = 1e3;

struct Fake {
  Fake() : motion(hapfem::client::DeviceHandPoke()), device(Settings(), motion.At(0.0)) {}
  static hapfem::client::SimulatedDeviceSettings Settings() {
    hapfem::client::SimulatedDeviceSettings s;  // the Touch: 3.3 N, 400 N/m, 2 N s/m
    s.info.name = "Touch";
    s.servo_period_s = hapfem::testing::kFakeServoPeriodS;
    return s;
  }
  hapfem::client::ProbeMotion motion;
  hapfem::client::SimulatedDevice device;
  double t_s = 0;
  bool forces = false, in_frame = false;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  long frames = 0;
};

std::unique_ptr<Fake> fake;
HDerror error = HD_SUCCESS;  // the newest error, taken by hdGetError
std::vector<std::pair<HDSchedulerCallback, void*>> callbacks;
std::thread scheduler;
std::atomic<bool> running{false};
std::mutex device_mutex;  // the scheduler thread and the caller's set-up calls

long LostAfter() {
  const char* n = std::getenv("HAPFEM_FAKE_HD_LOST_AFTER");
  return n != nullptr ? std::atol(n) : -1;
}

}  // namespace

#define FAKE_HD_API extern "C" __attribute__((visibility("default")))

FAKE_HD_API HHD hdInitDevice(const char*) {
  if (std::getenv("HAPFEM_FAKE_HD_NO_DEVICE") != nullptr) {
    error = HD_DEVICE_FAULT;
    return HD_INVALID_HANDLE;
  }
  fake = std::make_unique<Fake>();
  return 1;
}

FAKE_HD_API void hdDisableDevice(HHD) { fake.reset(); }

FAKE_HD_API void hdEnable(HDenum cap) {
  if (fake && cap == HD_FORCE_OUTPUT) fake->forces = true;
}

FAKE_HD_API HDErrorInfo hdGetError() {
  const HDErrorInfo e{error, 0, 1};
  error = HD_SUCCESS;
  return e;
}

FAKE_HD_API const char* hdGetErrorString(HDerror e) {
  switch (e) {
    case HD_SUCCESS:
      return "no error";
    case HD_DEVICE_FAULT:
      return "device fault: no device found";
    case HD_COMM_ERROR:
      return "communication error: the device was unplugged";
    case HD_ILLEGAL_BEGIN:
      return "illegal begin";
    default:
      return "unknown error";
  }
}

FAKE_HD_API void hdBeginFrame(HHD) {
  if (!fake || fake->in_frame) {
    error = HD_ILLEGAL_BEGIN;
    return;
  }
  fake->in_frame = true;
  const long after = LostAfter();
  if (after >= 0 && ++fake->frames > after) error = HD_COMM_ERROR;
}

FAKE_HD_API void hdEndFrame(HHD) {
  if (!fake) return;
  // The frame's force acts for one servo period; the hand moves on.
  fake->in_frame = false;
  fake->t_s += hapfem::testing::kFakeServoPeriodS;
  fake->device.set_hand_target(fake->motion.At(fake->t_s));
  fake->device.Command(fake->forces ? fake->force : Eigen::Vector3d::Zero());
}

FAKE_HD_API void hdGetDoublev(HDenum what, double* out) {
  if (!fake) return;
  const hapfem::client::DeviceState s = fake->device.Read();
  switch (what) {
    case HD_CURRENT_POSITION:
      for (int i = 0; i < 3; ++i) out[i] = s.position_m[i] * kMillimetresPerMetre;
      break;
    case HD_CURRENT_VELOCITY:
      for (int i = 0; i < 3; ++i) out[i] = s.velocity_m_per_s[i] * kMillimetresPerMetre;
      break;
    case HD_CURRENT_TRANSFORM:
      for (int i = 0; i < 16; ++i) out[i] = i % 5 == 0 ? 1.0 : 0.0;
      for (int i = 0; i < 3; ++i) out[12 + i] = s.position_m[i] * kMillimetresPerMetre;
      break;
    case HD_NOMINAL_MAX_FORCE:
      *out = 3.3;
      break;
    case HD_NOMINAL_MAX_STIFFNESS:
      *out = 0.4;  // N/mm
      break;
    case HD_NOMINAL_MAX_DAMPING:
      *out = 0.002;  // N s/mm
      break;
    case HD_MAX_WORKSPACE_DIMENSIONS: {
      const double box[6] = {-210, -110, -85, 210, 205, 130};  // mm
      for (int i = 0; i < 6; ++i) out[i] = box[i];
      break;
    }
    default:
      break;
  }
}

FAKE_HD_API void hdGetIntegerv(HDenum what, int* out) {
  if (what == HD_CURRENT_BUTTONS) *out = hapfem::testing::HeldButtons("HAPFEM_FAKE_HD_BUTTONS");
}

FAKE_HD_API void hdSetDoublev(HDenum what, const double* in) {
  if (fake && what == HD_CURRENT_FORCE) fake->force = Eigen::Vector3d(in[0], in[1], in[2]);
}

FAKE_HD_API HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback callback, void* data,
                                                     unsigned short) {
  std::lock_guard lock(device_mutex);
  callbacks.emplace_back(callback, data);
  return callbacks.size();
}

FAKE_HD_API void hdUnschedule(HDSchedulerHandle handle) {
  std::lock_guard lock(device_mutex);
  if (handle >= 1 && handle <= callbacks.size()) callbacks[handle - 1].first = nullptr;
}

// The scheduler: every callback once per millisecond on a thread of its own, until it says
// done or the scheduler stops.
FAKE_HD_API void hdStartScheduler() {
  running = true;
  scheduler = std::thread([] {
    auto next = std::chrono::steady_clock::now();
    while (running) {
      {
        std::lock_guard lock(device_mutex);
        for (auto& [callback, data] : callbacks)
          if (callback != nullptr && callback(data) != HD_CALLBACK_CONTINUE) callback = nullptr;
      }
      next += std::chrono::microseconds(1000);
      std::this_thread::sleep_until(next);
    }
  });
}

FAKE_HD_API void hdStopScheduler() {
  running = false;
  if (scheduler.joinable()) scheduler.join();
}
