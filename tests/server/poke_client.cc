#include "poke_client.h"

#include <chrono>
#include <thread>

#include "udp_test_client.h"

namespace hapfem::server::testing {

PokeResult Poke(uint16_t port, const PokeSettings& s) {
  UdpTestClient client(port);
  PokeResult result;
  if (!Welcomed(client.Handshake(client.MakeHello(wire::Role::Haptic, {})))) return result;
  const int total_ms = s.settle_ms + 2 * s.ramp_ms + s.hold_ms;
  // Send time of each pose by its Probe-channel sequence (sequences start at 1 here).
  std::vector<int64_t> sent_ns(total_ms + 2, 0);
  uint32_t first_sequence = 0, answered_up_to = 0;
  const auto take = [&](const Received& r) {
    const auto* m = std::get_if<protocol::ContactModel>(&r.datagram.message);
    if (!m) return;
    ++result.models;
    const uint32_t k = m->pose_sequence - first_sequence;
    if (m->pose_sequence > answered_up_to && k < sent_ns.size() && sent_ns[k] > 0) {
      result.latencies_ns.push_back(r.received_ns - sent_ns[k]);
      answered_up_to = m->pose_sequence;
    }
  };
  auto next = std::chrono::steady_clock::now();
  for (int ms = 0; ms < total_ms; ++ms) {
    const int t = ms - s.settle_ms;  // time into the poke
    const double f = t < 0                       ? 0.0
                     : t < s.ramp_ms             ? static_cast<double>(t) / s.ramp_ms
                     : t < s.ramp_ms + s.hold_ms ? 1.0
                                                 : static_cast<double>(total_ms - ms) / s.ramp_ms;
    // From 2 mm above the surface to depth_m into it.
    const double depth = -0.002 + f * (s.depth_m + 0.002);
    protocol::ProbePose pose;
    pose.pose = wire::Pose(wire::Vec3(static_cast<float>(s.x_m), 0.0f,
                                      static_cast<float>(s.surface_z_m + s.radius_m - depth)),
                           wire::Quat(1, 0, 0, 0));
    client.Send(wire::Channel::Probe, pose);
    const uint32_t sequence = client.last_sequence(wire::Channel::Probe);
    if (first_sequence == 0) first_sequence = sequence;
    if (sequence - first_sequence < sent_ns.size())
      sent_ns[sequence - first_sequence] = SteadyNowNs();
    // Receive until the next pose is due: poll wakes on arrival, so the times are exact.
    next += std::chrono::milliseconds(1);
    while (std::chrono::steady_clock::now() < next) {
      if (std::optional<Received> r = client.Receive(1)) take(*r);
    }
  }
  protocol::Goodbye bye;
  for (int i = 0; i < 3; ++i) client.Send(wire::Channel::Control, bye, /*repeat_control=*/true);
  return result;
}

}  // namespace hapfem::server::testing
