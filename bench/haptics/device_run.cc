#include "bench/haptics/device_run.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "clients/contact_renderer.h"

namespace hapfem::haptics {
namespace {

constexpr int kApproachTicks = 500, kHoldTicks = 1000, kReleaseTicks = 500, kRestTicks = 500;
constexpr int kSwingWindow = 300;  // ticks at the end of the hold
constexpr int64_t kTickNs = 1'000'000;

struct Sent {
  Vec3 position = Vec3::Zero(), velocity = Vec3::Zero();
};

}  // namespace

const char* ToString(Rendering rendering) {
  switch (rendering) {
    case Rendering::kForce:
      return "force";
    case Rendering::kModel:
      return "model";
    case Rendering::kModelPassivity:
      return "model+passivity";
  }
  return "?";
}

DeviceRunResult RunDevice(HapticRig* rig, const DeviceModel& model, const DeviceRunSettings& s) {
  const double dt = rig->timestep_s();
  const double surface = rig->SurfaceZ(s.x_m, s.y_m);
  const double above = surface + s.radius_m + 0.01,
               pressed = surface + s.radius_m - s.press_depth_m;
  const auto target_z = [&](int t) {
    if (t < kApproachTicks) return above + (pressed - above) * t / kApproachTicks;
    t -= kApproachTicks;
    if (t < kHoldTicks) return pressed;
    t -= kHoldTicks;
    if (t < kReleaseTicks) return pressed + (above - pressed) * t / kReleaseTicks;
    return above;
  };
  const client::DeviceInfo& limits = model.device.info;
  client::RendererSettings rs;
  rs.max_force_n = limits.max_force_n;
  rs.max_stiffness_n_per_m = limits.max_stiffness_n_per_m;
  rs.max_damping_n_s_per_m = limits.max_damping_n_s_per_m;
  rs.use_stiffness = s.rendering != Rendering::kForce;
  rs.passivity_control = s.rendering == Rendering::kModelPassivity;
  client::ContactRenderer renderer(rs);

  const int total = kApproachTicks + kHoldTicks + kReleaseTicks + kRestTicks;
  const int delay = std::max(0, s.delay_ticks);
  std::vector<Sent> poses(total + 1);
  std::vector<client::LocalContactModel> models(total + 1);
  client::SimulatedDeviceSettings ds = model.device;
  ds.servo_period_s = dt;
  client::SimulatedDevice hand_held(ds, Vec3(s.x_m, s.y_m, above));
  ProbeDrive drive;
  drive.active = true;
  drive.tool = {ToolShape::kSphere, s.radius_m, 0.0};
  drive.coupling = {std::min(s.coupling_n_per_m, limits.max_stiffness_n_per_m), 0.0};
  DeviceRunResult r;
  double swing_min = 1e9, swing_max = -1e9, hold_force = 0;
  for (int t = 0; t < total; ++t) {
    const client::DeviceState state = hand_held.Read();
    const Vec3& x = state.position_m;
    poses[t] = {x, state.velocity_m_per_s};
    // The server's tick: the pose sent `delay` ticks ago; its model leaves now.
    const Sent& in = poses[std::max(0, t - delay)];
    drive.position_m = in.position;
    drive.velocity_m_per_s = in.velocity;
    const ProbeResult result = rig->Step(drive);
    client::LocalContactModel& m = models[t];
    m.x0_m = in.position;
    m.force_n = result.force_n;
    m.stiffness_n_per_m = result.stiffness_n_per_m;
    m.validity_radius_m = rig->contact().settings().margin_m;
    // Valid for 5 ms after it arrives (the daemon's expiry must exceed the one-way delay).
    m.expires_ns = (t + delay + 5) * kTickNs;
    // The device's servo tick: the model that arrives now, then the force, held over the tick.
    if (t >= delay) renderer.SetModel(models[t - delay]);
    const Vec3 f = renderer.Render(x, t * kTickNs);
    r.max_force_n = std::max(r.max_force_n, f.norm());
    hand_held.set_hand_target(Vec3(s.x_m, s.y_m, target_z(t)));
    hand_held.Command(f);
    const Vec3& moved = hand_held.position();
    if (!moved.allFinite() || !f.allFinite()) {
      r.finite = false;
      break;
    }
    const int hold_end = kApproachTicks + kHoldTicks;
    if (t >= hold_end - kSwingWindow && t < hold_end) {
      swing_min = std::min(swing_min, moved.z());
      swing_max = std::max(swing_max, moved.z());
      hold_force += f.z() / kSwingWindow;
    }
  }
  r.energy_j = hand_held.energy_j();
  r.hold_swing_m = swing_max - swing_min;
  r.hold_force_n = hold_force;
  r.dissipated_j = renderer.dissipated_energy_j();
  return r;
}

}  // namespace hapfem::haptics
