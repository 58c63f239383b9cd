#include "clients/device_bridge.h"

#include <algorithm>
#include <chrono>
#include <thread>

namespace hapfem::client {

BridgeResult RunBridge(HapticDevice* device, Client* client, const BridgeSettings& s,
                       const std::function<void(double)>& every_tick) {
  BridgeResult r;
  const DeviceInfo info = device->info();
  RendererSettings rs = s.renderer;
  rs.max_force_n = info.max_force_n;
  rs.max_stiffness_n_per_m = info.max_stiffness_n_per_m;
  rs.max_damping_n_s_per_m = info.max_damping_n_s_per_m;
  rs.servo_period_s = 1.0 / s.servo_rate_hz;
  ContactRenderer renderer(rs);
  const int64_t period_ns = static_cast<int64_t>(1e9 / s.servo_rate_hz);
  const int pose_every = std::max(1, static_cast<int>(s.servo_rate_hz / s.pose_rate_hz + 0.5));
  const int64_t start = NowNs();
  const int64_t ticks = static_cast<int64_t>(s.duration_s * s.servo_rate_hz);
  uint32_t newest_model = 0;
  Eigen::Vector3d last = Eigen::Vector3d::Zero(), last_position = Eigen::Vector3d::Zero();
  for (int64_t tick = 0; tick < ticks; ++tick) {
    const int64_t due = start + tick * period_ns;
    std::this_thread::sleep_until(
        std::chrono::steady_clock::time_point(std::chrono::nanoseconds(due)));
    const int64_t now = NowNs();
    if (now - due > period_ns) ++r.late_ticks;
    if (every_tick) every_tick((now - start) * 1e-9);
    const DeviceState state = device->Read();
    // The force held since the last tick did its work along the path the device took since.
    if (tick > 0) r.measured_work_j += last.dot(state.position_m - last_position);
    last_position = state.position_m;
    if (!device->ok()) {
      device->Command(Eigen::Vector3d::Zero());
      r.device_error = device->error();
      break;
    }
    if (tick % pose_every == 0) {
      protocol::ProbePose pose;
      const Eigen::Vector3d& p = state.position_m;
      const Eigen::Vector3d& v = state.velocity_m_per_s;
      const Eigen::Quaterniond& q = state.orientation;
      pose.pose = wire::Pose(wire::Vec3(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                        static_cast<float>(p.z())),
                             wire::Quat(static_cast<float>(q.w()), static_cast<float>(q.x()),
                                        static_cast<float>(q.y()), static_cast<float>(q.z())));
      pose.linear_velocity_m_per_s = wire::Vec3(
          static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
      pose.buttons = state.buttons;
      pose.grasp = state.Holds(s.grasp_button);
      r.poses_sent += client->SendPose(pose) != 0;
    }
    if (const std::optional<ContactSample> m = client->contact_model();
        m && m->sequence != newest_model) {
      newest_model = m->sequence;
      renderer.SetModel(ToLocalModel(m->model, m->expires_ns));
      ++r.models_used;
      if (m->model.flags & static_cast<uint32_t>(wire::ContactFlags::Grasping)) ++r.grasped_models;
    }
    const Eigen::Vector3d f = renderer.Render(state.position_m, NowNs());
    device->Command(f);
    r.max_force_n = std::max(r.max_force_n, f.norm());
    r.max_force_change_n = std::max(r.max_force_change_n, (f - last).norm());
    last = f;
    ++r.servo_ticks;
  }
  r.dissipated_j = renderer.dissipated_energy_j();
  return r;
}

}  // namespace hapfem::client
