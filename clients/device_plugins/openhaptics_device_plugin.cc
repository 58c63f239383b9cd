// 3D Systems devices (Touch, Touch X, Phantom Premium) through the OpenHaptics HD API, as a
// device plugin: libhapfem-device-openhaptics.so. The SDK's libHD.so is loaded when the device
// is opened (dlopen, symbols by dlsym): nothing of it is needed to build hapfem. The HD API runs
// its own servo thread: a callback scheduled on it (hdScheduleAsynchronous) reads the device
// and renders the newest force in an hdBeginFrame/hdEndFrame pair each tick, and hands state
// and force to and from hapfem-device's loop through a seqlock (neither thread ever waits).
// The HD API's units are millimetres, mm/s, N, N/mm; the plugin speaks metres.
//   hapfem-device --device openhaptics[:DEVICE_NAME]   (the configuration's name; default one)
#include <hapfem/hapfem_device_plugin.h>

#include <Eigen/Geometry>

#include <atomic>
#include <cstdio>
#include <new>
#include <string>

#include "clients/device_plugins/hd_api.h"
#include "clients/device_plugins/sdk_library.h"

namespace {

using namespace hapfem::hd_api;  // NOLINT: the SDK's own names
using hapfem::device_plugins::OpenSdk;
using hapfem::device_plugins::Resolve;

constexpr const char* kLibrary = "libHD.so";
constexpr double kMetresPerMillimetre = 1e-3;

struct Hd {
  HHD (*init_device)(const char*);
  void (*disable_device)(HHD);
  void (*enable)(HDenum);
  void (*get_doublev)(HDenum, double*);
  void (*get_integerv)(HDenum, int*);
  void (*set_doublev)(HDenum, const double*);
  HDErrorInfo (*get_error)();
  const char* (*get_error_string)(HDerror);
  void (*begin_frame)(HHD);
  void (*end_frame)(HHD);
  void (*start_scheduler)();
  void (*stop_scheduler)();
  HDSchedulerHandle (*schedule_asynchronous)(HDSchedulerCallback, void*, unsigned short);
  void (*unschedule)(HDSchedulerHandle);
};

// One writer, one reader, neither waits: the reader retries while a write is under way.
template <typename T>
class SeqLock {
 public:
  void Write(const T& value) {
    const unsigned s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    value_ = value;
    sequence_.store(s + 2, std::memory_order_release);
  }
  T Read() const {
    for (;;) {
      const unsigned before = sequence_.load(std::memory_order_acquire);
      T copy = value_;
      std::atomic_thread_fence(std::memory_order_acquire);
      if (!(before & 1) && sequence_.load(std::memory_order_relaxed) == before) return copy;
    }
  }

 private:
  std::atomic<unsigned> sequence_{0};
  T value_{};
};

struct Force {
  double n[3] = {0, 0, 0};
};

}  // namespace

struct hapfem_device {
  void* library = nullptr;
  Hd hd{};
  HHD handle = HD_INVALID_HANDLE;
  HDSchedulerHandle callback = 0;
  hapfem_device_limits limits{};
  SeqLock<hapfem_device_state> state;  // written by the HD servo thread
  SeqLock<Force> force;                // written by hapfem-device's loop
  std::atomic<HDerror> lost{HD_SUCCESS};
  std::string error;
};

namespace {

// The HD servo thread's tick: read the device, render the newest force.
HDCallbackCode Servo(void* data) {
  hapfem_device* d = static_cast<hapfem_device*>(data);
  const Hd& hd = d->hd;
  hd.begin_frame(d->handle);
  double p[3], v[3], t[16];
  int buttons = 0;
  hd.get_doublev(HD_CURRENT_POSITION, p);
  hd.get_doublev(HD_CURRENT_VELOCITY, v);
  hd.get_doublev(HD_CURRENT_TRANSFORM, t);  // column-major 4x4, rotation in the upper 3x3
  hd.get_integerv(HD_CURRENT_BUTTONS, &buttons);
  const Force f = d->force.Read();
  hd.set_doublev(HD_CURRENT_FORCE, f.n);
  hd.end_frame(d->handle);
  const HDErrorInfo e = hd.get_error();
  if (e.errorCode != HD_SUCCESS) {
    d->lost.store(e.errorCode, std::memory_order_release);
    return HD_CALLBACK_DONE;
  }
  hapfem_device_state s{};
  for (int i = 0; i < 3; ++i) {
    s.position_m[i] = p[i] * kMetresPerMillimetre;
    s.velocity_m_per_s[i] = v[i] * kMetresPerMillimetre;
  }
  // The transform is column-major 4x4; its upper-left 3x3 is the rotation.
  const Eigen::Matrix4d transform = Eigen::Map<const Eigen::Matrix4d>(t);
  const Eigen::Quaterniond q{Eigen::Matrix3d(transform.topLeftCorner<3, 3>())};
  s.orientation[0] = q.w();
  s.orientation[1] = q.x();
  s.orientation[2] = q.y();
  s.orientation[3] = q.z();
  s.buttons = static_cast<uint32_t>(buttons);
  d->state.Write(s);
  return HD_CALLBACK_CONTINUE;
}

hapfem_device* Open(const char* options, char* error, size_t error_size) {
  hapfem_device* d = new (std::nothrow) hapfem_device;
  if (d == nullptr) return nullptr;
  const auto fail = [&](const std::string& why) -> hapfem_device* {
    std::snprintf(error, error_size, "%s", why.c_str());
    if (d->handle != HD_INVALID_HANDLE) d->hd.disable_device(d->handle);
    if (d->library != nullptr) dlclose(d->library);
    delete d;
    return nullptr;
  };
  std::string why;
  d->library = OpenSdk("openhaptics", kLibrary,
                       "install 3D Systems' OpenHaptics for Linux and its device driver, and put "
                       "the folder of libHD.so on LD_LIBRARY_PATH",
                       &why);
  if (d->library == nullptr) return fail(why);
  std::string missing;
  Hd& h = d->hd;
  if (!Resolve(d->library, "hdInitDevice", &h.init_device, &missing) ||
      !Resolve(d->library, "hdDisableDevice", &h.disable_device, &missing) ||
      !Resolve(d->library, "hdEnable", &h.enable, &missing) ||
      !Resolve(d->library, "hdGetDoublev", &h.get_doublev, &missing) ||
      !Resolve(d->library, "hdGetIntegerv", &h.get_integerv, &missing) ||
      !Resolve(d->library, "hdSetDoublev", &h.set_doublev, &missing) ||
      !Resolve(d->library, "hdGetError", &h.get_error, &missing) ||
      !Resolve(d->library, "hdGetErrorString", &h.get_error_string, &missing) ||
      !Resolve(d->library, "hdBeginFrame", &h.begin_frame, &missing) ||
      !Resolve(d->library, "hdEndFrame", &h.end_frame, &missing) ||
      !Resolve(d->library, "hdStartScheduler", &h.start_scheduler, &missing) ||
      !Resolve(d->library, "hdStopScheduler", &h.stop_scheduler, &missing) ||
      !Resolve(d->library, "hdScheduleAsynchronous", &h.schedule_asynchronous, &missing) ||
      !Resolve(d->library, "hdUnschedule", &h.unschedule, &missing)) {
    return fail(std::string("openhaptics: ") + kLibrary + " has no " + missing +
                " (not the HD API?)");
  }
  const auto hd_error = [&](const char* call) {
    const HDErrorInfo e = h.get_error();
    return e.errorCode == HD_SUCCESS
               ? std::string()
               : std::string("openhaptics: ") + call + ": " + h.get_error_string(e.errorCode);
  };
  const std::string name = options != nullptr ? options : "";
  d->handle = h.init_device(name.empty() ? nullptr : name.c_str());
  if (std::string e = hd_error("hdInitDevice"); d->handle == HD_INVALID_HANDLE || !e.empty())
    return fail(e.empty() ? "openhaptics: hdInitDevice: no device" : e);
  h.enable(HD_FORCE_OUTPUT);

  // Its limits, from the HD API (N, N/mm, N s/mm; the workspace in mm).
  hapfem_device_limits& l = d->limits;
  double value = 0, workspace[6] = {};
  h.get_doublev(HD_NOMINAL_MAX_FORCE, &value);
  l.max_force_n = value;
  h.get_doublev(HD_NOMINAL_MAX_STIFFNESS, &value);
  l.max_stiffness_n_per_m = value / kMetresPerMillimetre;
  h.get_doublev(HD_NOMINAL_MAX_DAMPING, &value);
  l.max_damping_n_s_per_m = value / kMetresPerMillimetre;
  h.get_doublev(HD_MAX_WORKSPACE_DIMENSIONS, workspace);
  for (int i = 0; i < 3; ++i) {
    l.workspace_min_m[i] = workspace[i] * kMetresPerMillimetre;
    l.workspace_max_m[i] = workspace[3 + i] * kMetresPerMillimetre;
  }
  if (std::string e = hd_error("hdGetDoublev"); !e.empty()) return fail(e);
  std::snprintf(l.name, sizeof l.name, "%s (OpenHaptics)",
                name.empty() ? "default device" : name.c_str());
  hapfem_device_state still{};  // until the first servo tick: at rest, unrotated
  still.orientation[0] = 1.0;
  d->state.Write(still);
  d->callback = h.schedule_asynchronous(Servo, d, HD_MAX_SCHEDULER_PRIORITY);
  h.start_scheduler();
  if (std::string e = hd_error("hdStartScheduler"); !e.empty()) return fail(e);
  return d;
}

void Close(hapfem_device* d) {
  if (d == nullptr) return;
  d->force.Write(Force{});
  d->hd.stop_scheduler();
  d->hd.unschedule(d->callback);
  d->hd.disable_device(d->handle);
  dlclose(d->library);
  delete d;
}

int Limits(hapfem_device* d, hapfem_device_limits* limits) {
  *limits = d->limits;
  return HAPFEM_DEVICE_OK;
}

int Lost(hapfem_device* d) {
  const HDerror e = d->lost.load(std::memory_order_acquire);
  if (e == HD_SUCCESS) return HAPFEM_DEVICE_OK;
  d->error = std::string("the HD servo loop stopped: ") + d->hd.get_error_string(e);
  return HAPFEM_DEVICE_E_LOST;
}

int Read(hapfem_device* d, hapfem_device_state* state) {
  if (const int lost = Lost(d); lost != HAPFEM_DEVICE_OK) return lost;
  *state = d->state.Read();
  return HAPFEM_DEVICE_OK;
}

int Write(hapfem_device* d, const double f[3], const double*) {
  if (const int lost = Lost(d); lost != HAPFEM_DEVICE_OK) return lost;
  d->force.Write(Force{{f[0], f[1], f[2]}});
  return HAPFEM_DEVICE_OK;
}

const char* LastError(hapfem_device* d) { return d->error.c_str(); }

const hapfem_device_plugin kPlugin = {HAPFEM_DEVICE_PLUGIN_ABI,
                                      sizeof(hapfem_device_plugin),
                                      "openhaptics",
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
