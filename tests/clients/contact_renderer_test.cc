#include "clients/contact_renderer.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace hapfem::client
