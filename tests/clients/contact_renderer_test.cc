#include "clients/contact_renderer.h"

#include <gtest/gtest.h>

#include "clients/simulated_device.h"

namespace hapfem::client {
namespace {

constexpr int64_t kTickNs = 1'000'000;

// Pressing down on a surface below: 1 N up at x0, 500 N/m along z.
LocalContactModel Press(double fz = 1.0, int64_t expires_ns = 100 * kTickNs) {
  LocalContactModel m;
  m.x0_m = Eigen::Vector3d(0, 0, 0.01);
  m.force_n = Eigen::Vector3d(0, 0, fz);
  m.stiffness_n_per_m = Eigen::Vector3d(0, 0, -500).asDiagonal();
  m.validity_radius_m = 0.005;
  m.expires_ns = expires_ns;
  return m;
}

RendererSettings Settings() {
  RendererSettings s;
  s.crossfade_ticks = 4;
  s.ramp_ticks = 10;
  s.max_force_n = 3.3;
  s.max_stiffness_n_per_m = 400;
  s.max_change_n_per_tick = 100;  // off, but in SlewsAtMostItsClampPerTick
  s.passivity_control = false;    // the model's own rules; the controller has tests below
  return s;
}

TEST(ContactRendererTest, NoModelNoForce) {
  ContactRenderer r(Settings());
  EXPECT_TRUE(r.Render(Eigen::Vector3d::Zero(), 0).isZero());
}

TEST(ContactRendererTest, RendersTheLinearModelWithTheStiffnessClampedToTheDevice) {
  ContactRenderer r(Settings());
  r.SetModel(Press());
  // The first model fades in from itself: F0 + K dx at once, K scaled to 400 N/m.
  const Eigen::Vector3d f = r.Render(Eigen::Vector3d(0, 0, 0.008), 0);  // 2 mm further in
  EXPECT_NEAR(f.z(), 1.0 + 400 * 0.002, 1e-12);
  // Beyond the validity radius the model is held at its edge.
  EXPECT_NEAR(r.Render(Eigen::Vector3d(0, 0, 0.0), kTickNs).z(), 1.0 + 400 * 0.005, 1e-12);
}

TEST(ContactRendererTest, NeverPullsTheHandIntoTheSurface) {
  ContactRenderer r(Settings());
  r.SetModel(Press());
  // Withdrawing 4 mm: 1 N - 1.6 N would pull; the renderer sends zero.
  EXPECT_TRUE(r.Render(Eigen::Vector3d(0, 0, 0.014), 0).isZero());
}

TEST(ContactRendererTest, CrossFadesToANewModelOverItsTicks) {
  ContactRenderer r(Settings());
  r.SetModel(Press(1.0));
  const Eigen::Vector3d x0(0, 0, 0.01);
  r.Render(x0, 0);
  r.SetModel(Press(2.0));
  double expected[] = {1.25, 1.5, 1.75, 2.0, 2.0};
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(r.Render(x0, (k + 1) * kTickNs).z(), expected[k], 1e-12);
}

TEST(ContactRendererTest, RampsToZeroWhenTheModelExpires) {
  ContactRenderer r(Settings());
  r.SetModel(Press(2.0, /*expires_ns=*/3 * kTickNs));
  const Eigen::Vector3d x0(0, 0, 0.01);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.Render(x0, k * kTickNs).z(), 2.0, 1e-12);
  for (int k = 1; k <= 10; ++k)
    EXPECT_NEAR(r.Render(x0, (2 + k) * kTickNs).z(), 2.0 * (1.0 - k / 10.0), 1e-12) << k;
  EXPECT_TRUE(r.Render(x0, 20 * kTickNs).isZero());
}

// After an expiry (a network blackout) the next model fades in from what was rendered — the
// ramped-down force — not from the stale model's full force (found by the fault matrix: a
// 2 N jump in one tick after a 300 ms blackout).
TEST(ContactRendererTest, AModelAfterAnExpiryFadesInFromWhatWasRendered) {
  RendererSettings s = Settings();
  s.crossfade_ticks = 4;
  ContactRenderer r(s);
  r.SetModel(Press(2.0, /*expires_ns=*/3 * kTickNs));
  const Eigen::Vector3d x0(0, 0, 0.01);
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  for (int k = 0; k < 20; ++k) last = r.Render(x0, k * kTickNs);
  EXPECT_TRUE(last.isZero());  // ramped out
  r.SetModel(Press(2.0, /*expires_ns=*/100 * kTickNs));
  for (int k = 20; k < 30; ++k) {
    const Eigen::Vector3d f = r.Render(x0, k * kTickNs);
    EXPECT_LE((f - last).norm(), 0.5 + 1e-12) << k;  // 2 N over 4 ticks
    last = f;
  }
  EXPECT_NEAR(last.z(), 2.0, 1e-12);
}

TEST(ContactRendererTest, SlewsAtMostItsClampPerTick) {
  RendererSettings s = Settings();
  s.max_change_n_per_tick = 1.0;
  ContactRenderer r(s);
  r.SetModel(Press(3.0));
  const Eigen::Vector3d x0(0, 0, 0.01);
  EXPECT_NEAR(r.Render(x0, 0).z(), 1.0, 1e-12);  // from zero, 1 N per tick
  EXPECT_NEAR(r.Render(x0, kTickNs).z(), 2.0, 1e-12);
  EXPECT_NEAR(r.Render(x0, 2 * kTickNs).z(), 3.0, 1e-12);
  LocalContactModel flipped = Press(3.0);  // a model pulling the other way at once
  flipped.force_n = -flipped.force_n;
  r.SetModel(flipped);
  Eigen::Vector3d last = r.Render(x0, 3 * kTickNs);
  for (int k = 4; k < 20; ++k) {
    const Eigen::Vector3d f = r.Render(x0, k * kTickNs);
    EXPECT_LE((f - last).norm(), 1.0 + 1e-12);
    last = f;
  }
}

TEST(ContactRendererTest, ClampsTheForceAndRefusesNonFiniteModels) {
  ContactRenderer r(Settings());
  r.SetModel(Press(10.0));
  EXPECT_NEAR(r.Render(Eigen::Vector3d(0, 0, 0.01), 0).norm(), 3.3, 1e-12);
  LocalContactModel bad = Press();
  bad.force_n.x() = NAN;
  ContactRenderer fresh(Settings());
  fresh.SetModel(bad);
  EXPECT_TRUE(fresh.Render(Eigen::Vector3d(0, 0, 0.01), 0).isZero());
}

TEST(ContactRendererTest, ZeroOrderHoldIgnoresTheStiffness) {
  RendererSettings s = Settings();
  s.use_stiffness = false;
  ContactRenderer r(s);
  r.SetModel(Press());
  EXPECT_NEAR(r.Render(Eigen::Vector3d(0, 0, 0.008), 0).z(), 1.0, 1e-12);
}

TEST(ContactRendererTest, TakesAContactModelMessage) {
  protocol::ContactModel m;
  m.pose = wire::Pose(wire::Vec3(1, 2, 3), wire::Quat(1, 0, 0, 0));
  m.force_n = wire::Vec3(0, 0, 1.5f);
  std::array<float, 9> k{-100, 0, 0, 0, -200, 0, 0, 0, -300};
  m.stiffness_n_per_m = wire::Mat3(flatbuffers::span<const float, 9>(k));
  m.validity_radius_m = 0.004f;
  const LocalContactModel local = ToLocalModel(m, 42);
  EXPECT_EQ(local.x0_m, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(local.force_n.z(), 1.5);
  EXPECT_EQ(local.stiffness_n_per_m(1, 1), -200);
  EXPECT_EQ(local.stiffness_n_per_m(2, 2), -300);
  EXPECT_NEAR(local.validity_radius_m, 0.004, 1e-9);
  EXPECT_EQ(local.expires_ns, 42);
}

// A wall at z = 0 of 400 N/m (force up below it), pressed by the simulated Touch whose hand
// pulls it to 10 mm below the wall and holds it there, the renderer's model computed at the
// device's pose `delay_ticks` ago each tick (the network delay of docs/HAPTICS.md's bench).
struct WallRun {
  double work_j = 0;        // by the rendered force on the device
  double dissipated_j = 0;  // by the passivity controller's damper
  double hold_force_n = 0;  // rendered, at the end
  double swing_m = 0;       // of the device's height over the last 300 ticks
};

WallRun PressAWall(int delay_ticks, bool use_stiffness, bool passivity) {
  constexpr double kWall = 400.0;
  RendererSettings s;
  s.max_force_n = 3.3;
  s.max_stiffness_n_per_m = kWall;
  s.use_stiffness = use_stiffness;
  s.passivity_control = passivity;
  ContactRenderer r(s);
  SimulatedDevice device(SimulatedDeviceSettings(), Eigen::Vector3d(0, 0, 0.01));
  std::vector<Eigen::Vector3d> poses;
  WallRun run;
  double low = 1e9, high = -1e9;
  constexpr int kTicks = 3000;
  for (int t = 0; t < kTicks; ++t) {
    const Eigen::Vector3d x = device.Read().position_m;
    poses.push_back(x);
    const Eigen::Vector3d at = poses[std::max(0, t - delay_ticks)];
    LocalContactModel m;
    m.x0_m = at;
    m.force_n = Eigen::Vector3d(0, 0, std::max(0.0, -kWall * at.z()));
    m.stiffness_n_per_m = Eigen::Vector3d(0, 0, m.force_n.z() > 0 ? -kWall : 0).asDiagonal();
    m.validity_radius_m = 0.005;
    m.expires_ns = (t + 5) * kTickNs;
    r.SetModel(m);
    const Eigen::Vector3d f = r.Render(x, t * kTickNs);
    device.set_hand_target(Eigen::Vector3d(0, 0, t < 500 ? 0.01 - 0.02 * t / 500 : -0.01));
    device.Command(f);
    if (t >= kTicks - 300) {
      low = std::min(low, x.z());
      high = std::max(high, x.z());
    }
    run.hold_force_n = f.z();
  }
  run.work_j = device.energy_j();
  run.dissipated_j = r.dissipated_energy_j();
  run.swing_m = high - low;
  return run;
}

// The hand (300 N/m) 10 mm into a 400 N/m wall rests where the two balance: 10 mm * 300 * 400 /
// 700 = 1.714 N.
constexpr double kWallHoldN = 0.01 * 300.0 * 400.0 / 700.0;

TEST(ContactRendererPassivityTest, TakesOutWhatADelayedForceGenerates) {
  // The force alone, 20 ms late: the wall pushes the hand back harder than it was pushed in.
  const WallRun active = PressAWall(20, /*use_stiffness=*/false, /*passivity=*/false);
  EXPECT_GT(active.work_j, 1e-3);
  EXPECT_GT(active.swing_m, 1e-3);
  const WallRun controlled = PressAWall(20, /*use_stiffness=*/false, /*passivity=*/true);
  // Passive within the integration's rounding (the bench's bound), settled, the wall still felt.
  EXPECT_LE(controlled.work_j, 1e-6);
  EXPECT_GT(controlled.dissipated_j, 0.0);
  EXPECT_LT(controlled.swing_m, 5e-4);
  EXPECT_NEAR(controlled.hold_force_n, kWallHoldN, 0.1 * kWallHoldN);
}

TEST(ContactRendererPassivityTest, TakesOnlyTheZeroOrderHoldsShareFromAnExactSpring) {
  // The local model without delay is the wall itself; what is left is the zero-order hold's
  // own generation, k/2 per tick's move squared (a pressing hand's 40 um per tick: 3.5 % of the
  // spring's energy at the hold here), which the controller takes out, the damper while the
  // device moves, the rest from the force.
  const WallRun plain = PressAWall(0, true, false);
  const WallRun controlled = PressAWall(0, true, true);
  const double stored_j = 0.5 * kWallHoldN * kWallHoldN / 400.0;
  EXPECT_NEAR(plain.hold_force_n, kWallHoldN, 1e-3);
  EXPECT_NEAR(controlled.hold_force_n, kWallHoldN, 0.03 * kWallHoldN);
  EXPECT_LE(controlled.work_j, 0.0);
  EXPECT_LT(controlled.dissipated_j, 0.05 * stored_j);
}

TEST(ContactRendererPassivityTest, AModelFoundInsideGivesBackOnlyWhatTheHandPutIn) {
  RendererSettings s;
  s.max_change_n_per_tick = 100;
  ContactRenderer r(s);
  r.SetModel(Press(2.0));  // 2 N at z = 10 mm, the device already there, still
  const Eigen::Vector3d x0(0, 0, 0.01);
  EXPECT_TRUE(r.Render(x0, 0).isZero());  // nothing stored: a push now would be energy made up
  EXPECT_TRUE(r.Render(x0, kTickNs).isZero());
  // The hand pushes 2 mm further in over 20 ticks, then withdraws: what the force gives back on
  // the way out is at most what the hand did against it on the way in.
  double work_j = 0;
  Eigen::Vector3d x = x0, f = Eigen::Vector3d::Zero();
  for (int k = 1; k <= 40; ++k) {
    const Eigen::Vector3d next = x0 - Eigen::Vector3d(0, 0, 1e-4 * (k <= 20 ? k : 40 - k));
    work_j += f.dot(next - x);
    x = next;
    f = r.Render(x, (k + 1) * kTickNs);
    if (k == 20) {
      EXPECT_GT(f.z(), 0.5);  // the surface is felt from where the hand found it
    }
  }
  EXPECT_LE(work_j, 1e-12);
  EXPECT_GE(r.observed_energy_j(), -1e-12);
}

}  // namespace
}  // namespace hapfem::client
