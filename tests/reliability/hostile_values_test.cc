// Issue 9's hostile values (docs/RELIABILITY.md): a haptic session on the real hapfemd sends,
// one pose per millisecond, honest presses into the beam interleaved with NaN and infinite
// positions, zero and non-unit quaternions, positions at 1e30 m and at the float limit, a
// velocity of 1e30 m/s and poses that teleport between the middle of the body and far above
// it. Every contact model that comes back must stay inside the force envelope the Hello asked
// for (|F| <= 3.3 N, at most 1 N change per tick, |K| <= 400 N/m, all finite); the values
// the decoder must refuse are counted exactly as bad values; the session survives and an
// honest press afterwards feels what it felt before. 127.0.0.1 only; bounded.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <thread>

#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "udp_test_client.h"

namespace hapfem::reliability {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::Received;
using server::testing::UdpTestClient;

// The device the test's Hello declares (UdpTestClient::MakeHello).
constexpr double kDeviceMaxForceN = 3.3, kDeviceMaxStiffnessNPerM = 400;
constexpr double kMaxChangeNPerTick = 1.0;  // [force] max_change_n_per_tick
constexpr double kTolerance = 1e-4;         // float rounding of the wire's forces
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNotANumber = std::numeric_limits<float>::quiet_NaN();
constexpr float kMax = std::numeric_limits<float>::max();

enum class Kind {
  kHonest,
  kNaN,
  kInfinite,
  kZeroQuaternion,
  kLongQuaternion,
  kFar,
  kFloatMax,
  kFast,
  kTeleportIn,
  kTeleportOut,
  kCount
};

// The beam's top face is at z = 0.05 m; a 2 cm sphere centred at z = 0.06 m above x = 0.35 m
// presses 1 cm into it.
protocol::ProbePose Pose(Kind kind) {
  wire::Vec3 p(0.35f, 0.0f, 0.06f);
  wire::Quat q(1, 0, 0, 0);
  wire::Vec3 v(0, 0, 0);
  switch (kind) {
    case Kind::kNaN:
      p = wire::Vec3(kNotANumber, 0, 0.06f);
      break;
    case Kind::kInfinite:
      p = wire::Vec3(0.35f, -kInf, 0.06f);
      break;
    case Kind::kZeroQuaternion:
      q = wire::Quat(0, 0, 0, 0);
      break;
    case Kind::kLongQuaternion:
      q = wire::Quat(2, 0, 0, 0);
      break;
    case Kind::kFar:
      p = wire::Vec3(1e30f, 1e30f, 1e30f);
      break;
    case Kind::kFloatMax:
      p = wire::Vec3(-kMax, kMax, -kMax);
      break;
    case Kind::kFast:
      v = wire::Vec3(1e30f, -1e30f, 1e30f);
      break;
    case Kind::kTeleportIn:
      p = wire::Vec3(0.2f, 0.0f, 0.0f);
      break;  // the beam's middle
    case Kind::kTeleportOut:
      p = wire::Vec3(0.35f, 0.0f, 0.5f);
      break;
    default:
      break;
  }
  protocol::ProbePose pose;
  pose.pose = wire::Pose(p, q);
  pose.linear_velocity_m_per_s = v;
  return pose;
}

bool RefusedByTheDecoder(Kind k) {
  return k == Kind::kNaN || k == Kind::kInfinite || k == Kind::kZeroQuaternion ||
         k == Kind::kLongQuaternion;
}

Eigen::Vector3d Force(const protocol::ContactModel& m) {
  return {m.force_n.x(), m.force_n.y(), m.force_n.z()};
}

struct Envelope {
  int64_t models = 0, previous_tick = -1;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  double max_force_n = 0, max_change_n_per_tick = 0, max_stiffness_n_per_m = 0;
  int64_t non_finite = 0;

  void Take(const protocol::ContactModel& m) {
    ++models;
    const Eigen::Vector3d f = Force(m);
    Eigen::Matrix3d k;
    for (int i = 0; i < 9; ++i) k(i / 3, i % 3) = m.stiffness_n_per_m.m()->Get(i);
    if (!f.allFinite() || !k.allFinite()) {
      ++non_finite;
      return;
    }
    max_force_n = std::max(max_force_n, f.norm());
    const auto tick = static_cast<int64_t>(m.sim_tick);
    if (previous_tick >= 0 && tick > previous_tick) {
      const double per_tick = (f - previous).norm() / static_cast<double>(tick - previous_tick);
      max_change_n_per_tick = std::max(max_change_n_per_tick, per_tick);
    }
    if (tick > previous_tick) {
      previous_tick = tick;
      previous = f;
    }
    const double spectral =
        std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(k.transpose() * k)
                                    .eigenvalues()
                                    .maxCoeff()));
    max_stiffness_n_per_m = std::max(max_stiffness_n_per_m, spectral);
  }
};

// Sends `count` poses of kind(i), one per millisecond, and takes every model that comes back.
template <typename KindOf>
Eigen::Vector3d SendPoses(UdpTestClient* client, int count, KindOf kind_of, Envelope* envelope,
                          int64_t* refused_sent) {
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < count; ++i) {
    const Kind kind = kind_of(i);
    client->Send(wire::Channel::Probe, Pose(kind));
    *refused_sent += RefusedByTheDecoder(kind);
    next += std::chrono::milliseconds(1);
    while (std::optional<Received> r = client->Receive(0)) {
      if (const auto* m = std::get_if<protocol::ContactModel>(&r->datagram.message)) {
        envelope->Take(*m);
        last = Force(*m);
      }
    }
    std::this_thread::sleep_until(next);
  }
  return last;
}

TEST(HostileValuesTest, TheForceStaysInsideItsEnvelopeWhateverThePosesSay) {
  // A coupling with damping, so that the 1e30 m/s velocity reaches the force computation.
  DaemonProcess daemon(DaemonConfigText("[probe]\ncoupling_damping_n_s_per_m = 2.0\n"));
  ASSERT_TRUE(daemon.running());
  UdpTestClient client(daemon.udp_port());
  const std::optional<Received> welcome =
      client.Handshake(client.MakeHello(wire::Role::Haptic, {}));
  ASSERT_TRUE(welcome && std::holds_alternative<protocol::Welcome>(welcome->datagram.message));

  Envelope envelope;
  int64_t refused_sent = 0;
  const auto honest = [](int) { return Kind::kHonest; };
  // Out of the body first (the guard arms on a small force), then the press, held to settle.
  SendPoses(
      &client, 200, [](int) { return Kind::kTeleportOut; }, &envelope, &refused_sent);
  const Eigen::Vector3d before = SendPoses(&client, 800, honest, &envelope, &refused_sent);
  // Two seconds of every hostile kind in turn, between honest presses.
  constexpr int kHostile = 2000;
  SendPoses(
      &client, kHostile,
      [](int i) { return i % 2 ? Kind::kHonest : static_cast<Kind>(1 + (i / 2) % 9); }, &envelope,
      &refused_sent);
  // Recovery: out of the body (to arm again, should anything have disarmed it), then the press.
  SendPoses(
      &client, 200, [](int) { return Kind::kTeleportOut; }, &envelope, &refused_sent);
  const Eigen::Vector3d after = SendPoses(&client, 800, honest, &envelope, &refused_sent);

  const std::string metrics = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  const double bad_values =
      client::MetricValue(metrics, "hapfem_datagrams_dropped_total{reason=\"bad_value\"}");
  const double resets = client::MetricValue(metrics, "hapfem_solver_resets_total");
  std::printf(
      "hostile values: %lld contact models, max |F| %.3f N, max change %.3f N/tick, max |K| %.1f "
      "N/m, non-finite %lld; %lld poses the decoder must refuse, %.0f counted as bad values; "
      "solver resets %.0f; press force before %.3f N, after %.3f N\n",
      static_cast<long long>(envelope.models), envelope.max_force_n, envelope.max_change_n_per_tick,
      envelope.max_stiffness_n_per_m, static_cast<long long>(envelope.non_finite),
      static_cast<long long>(refused_sent), bad_values, resets, before.norm(), after.norm());

  EXPECT_GT(envelope.models, (200 + 800 + kHostile + 200 + 800) / 2);  // the session survived
  EXPECT_EQ(envelope.non_finite, 0);
  EXPECT_LE(envelope.max_force_n, kDeviceMaxForceN + kTolerance);
  EXPECT_LE(envelope.max_change_n_per_tick, kMaxChangeNPerTick + kTolerance);
  EXPECT_LE(envelope.max_stiffness_n_per_m, kDeviceMaxStiffnessNPerM * (1 + kTolerance));
  EXPECT_EQ(bad_values, static_cast<double>(refused_sent));  // loopback: nothing lost
  EXPECT_GT(before.norm(), 0.2);
  EXPECT_NEAR(after.norm(), before.norm(), 0.05 * before.norm());
}

}  // namespace
}  // namespace hapfem::reliability
