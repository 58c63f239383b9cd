// Issue 9's hostile values (docs/RELIABILITY.md): a haptic session on the real hapfemd sends,
// one pose per millisecond, honest presses into the beam interleaved with NaN and infinite
// positions, zero and non-unit quaternions, positions at 1e30 m and at the float limit, a
// velocity of 1e30 m/s (all refused by the decoder), positions and velocities at the largest
// the decoder takes (10 km, 1,000 m/s) and poses that teleport between the middle of the body
// and far above it. Every contact model that comes back must stay inside the force envelope
// the Hello asked for (|F| <= 3.3 N, at most 1 N change per tick, |K| <= 400 N/m, all finite);
// the values the decoder must refuse are counted exactly as bad values; the session survives
// and an honest press afterwards feels what it felt before. 127.0.0.1 only; bounded.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <limits>

#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "paced_poses.h"
#include "udp_test_client.h"

namespace hapfem::reliability {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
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
  kFarthestAllowed,  // at the bounds (protocol/codec.h): taken, and the proxy thrown 10 km
  kFastestAllowed,
};
constexpr int kHostileKinds = static_cast<int>(Kind::kFastestAllowed);  // every kind but kHonest

// The press (paced_poses.h) with one hostile value.
protocol::ProbePose Hostile(Kind kind) {
  wire::Vec3 p = Press().pose.position_m();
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
      p = Away().pose.position_m();
      break;
    case Kind::kFarthestAllowed:
      p = wire::Vec3(protocol::kMaxProbePositionM, -protocol::kMaxProbePositionM,
                     protocol::kMaxProbePositionM);
      break;
    case Kind::kFastestAllowed:
      v = wire::Vec3(-protocol::kMaxProbeSpeedMPerS, protocol::kMaxProbeSpeedMPerS,
                     -protocol::kMaxProbeSpeedMPerS);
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
         k == Kind::kLongQuaternion || k == Kind::kFar || k == Kind::kFloatMax || k == Kind::kFast;
}

double SpectralNorm(const Eigen::Matrix3d& k) {
  return std::sqrt(std::max(
      0.0,
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(k.transpose() * k).eigenvalues().maxCoeff()));
}

TEST(HostileValuesTest, TheForceStaysInsideItsEnvelopeWhateverThePosesSay) {
  // A coupling with damping, so that the velocities reach the force computation.
  DaemonProcess daemon(DaemonConfigText("[probe]\ncoupling_damping_n_s_per_m = 2.0\n"));
  ASSERT_TRUE(daemon.running());
  UdpTestClient client(daemon.udp_port());
  ASSERT_TRUE(
      server::testing::Welcomed(client.Handshake(client.MakeHello(wire::Role::Haptic, {}))));

  PacedPoses poses(&client);
  int64_t refused_sent = 0;
  // Out of the body first (the guard arms on a small force), then the press, held to settle.
  poses.HoldForModels(200, Away());
  poses.HoldForModels(800, Press());
  const Eigen::Vector3d before = poses.models().back().force_n;
  // Two seconds of every hostile kind in turn, between honest presses.
  constexpr int kHostile = 2000;
  poses.Send(kHostile, [&](int i) {
    const Kind kind = i % 2 ? Kind::kHonest : static_cast<Kind>(1 + (i / 2) % kHostileKinds);
    refused_sent += RefusedByTheDecoder(kind);
    return Hostile(kind);
  });
  // Recovery: out of the body (to arm again, should anything have disarmed it), then the press.
  const size_t models_before_recovery = poses.models().size();
  poses.HoldForModels(200, Away());
  poses.HoldForModels(800, Press());
  const Eigen::Vector3d after = poses.models().back().force_n;

  double max_force_n = 0, max_stiffness_n_per_m = 0;
  int64_t non_finite = 0;
  for (const ModelSeen& m : poses.models()) {
    if (!m.force_n.allFinite() || !m.stiffness_n_per_m.allFinite()) {
      ++non_finite;
      continue;
    }
    max_force_n = std::max(max_force_n, m.force_n.norm());
    max_stiffness_n_per_m = std::max(max_stiffness_n_per_m, SpectralNorm(m.stiffness_n_per_m));
  }
  const double max_change_n_per_tick = MaxChangePerTick(poses.models());
  const auto models = static_cast<long long>(poses.models().size());

  const std::string metrics = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  const double bad_values =
      client::MetricValue(metrics, "hapfem_datagrams_dropped_total{reason=\"bad_value\"}");
  const double resets = client::MetricValue(metrics, "hapfem_solver_resets_total");
  std::printf(
      "hostile values: %lld contact models, max |F| %.3f N, max change %.3f N/tick, max |K| %.1f "
      "N/m, non-finite %lld; %lld poses the decoder must refuse, %.0f counted as bad values; "
      "solver resets %.0f; press force before %.3f N, after %.3f N\n",
      models, max_force_n, max_change_n_per_tick, max_stiffness_n_per_m,
      static_cast<long long>(non_finite), static_cast<long long>(refused_sent), bad_values, resets,
      before.norm(), after.norm());

  // The session survived: it was answered after the hostile poses, and never timed out.
  EXPECT_GT(poses.models().size(), models_before_recovery);
  EXPECT_EQ(client::MetricValue(metrics, "hapfem_sessions"), 1.0);
  EXPECT_EQ(client::MetricValue(metrics, "hapfem_sessions_timed_out_total"), 0.0);
  EXPECT_EQ(non_finite, 0);
  EXPECT_LE(max_force_n, kDeviceMaxForceN + kTolerance);
  EXPECT_LE(max_change_n_per_tick, kMaxChangeNPerTick + kTolerance);
  EXPECT_LE(max_stiffness_n_per_m, kDeviceMaxStiffnessNPerM * (1 + kTolerance));
  EXPECT_EQ(bad_values, static_cast<double>(refused_sent));  // loopback: nothing lost
  EXPECT_GT(before.norm(), 0.2);
  EXPECT_NEAR(after.norm(), before.norm(), 0.05 * before.norm());
}

}  // namespace
}  // namespace hapfem::reliability
