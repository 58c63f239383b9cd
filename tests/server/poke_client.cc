#include "poke_client.h"

#include <chrono>
#include <thread>

#include "udp_test_client.h"

namespace hapfem::server::testing {

int64_t Poke(uint16_t port, const PokeSettings& s) {
  UdpTestClient client(port);
  const std::optional<Received> welcome =
      client.Handshake(client.MakeHello(wire::Role::Haptic, {}));
  if (!welcome || !std::holds_alternative<protocol::Welcome>(welcome->datagram.message)) return 0;
  const int total_ms = s.settle_ms + 2 * s.ramp_ms + s.hold_ms;
  int64_t models = 0;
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
    while (std::optional<Received> r = client.Receive(0))
      models += std::holds_alternative<protocol::ContactModel>(r->datagram.message);
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  protocol::Goodbye bye;
  for (int i = 0; i < 3; ++i) client.Send(wire::Channel::Control, bye, /*repeat_control=*/true);
  return models;
}

}  // namespace hapfem::server::testing
