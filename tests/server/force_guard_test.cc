#include "server/force_guard.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hapfem::server {
namespace {

// Armed from the start (arming has its own test).
const ForceGuardSettings kSettings{
    .hold_ticks = 3, .ramp_ticks = 4, .max_force_n = 5.0, .max_change_n = 10.0, .arm_ticks = 0};

TEST(ForceGuardTest, MissedTicksHoldThenRampToZero) {
  ForceGuard g(kSettings);
  EXPECT_EQ(g.Fresh(Eigen::Vector3d(0, 0, 2)), Eigen::Vector3d(0, 0, 2));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(g.Missed(), Eigen::Vector3d(0, 0, 2)) << i;  // hold
  EXPECT_NEAR(g.Missed().z(), 1.5, 1e-12);  // ramp: 3/4, 2/4, 1/4, 0
  EXPECT_NEAR(g.Missed().z(), 1.0, 1e-12);
  EXPECT_NEAR(g.Missed().z(), 0.5, 1e-12);
  EXPECT_EQ(g.Missed(), Eigen::Vector3d::Zero());
  EXPECT_EQ(g.Missed(), Eigen::Vector3d::Zero());  // and stays there
  EXPECT_EQ(g.stale_ticks(), 8);
  EXPECT_EQ(g.Fresh(Eigen::Vector3d(1, 0, 0)), Eigen::Vector3d(1, 0, 0));  // recovers
  EXPECT_EQ(g.stale_ticks(), 0);
}

TEST(ForceGuardTest, SkippedTicksCountAsMissedOnes) {
  ForceGuard skipped(kSettings), missed(kSettings);
  skipped.Fresh(Eigen::Vector3d(0, 0, 2));
  missed.Fresh(Eigen::Vector3d(0, 0, 2));
  skipped.Skipped(4);
  for (int i = 0; i < 4; ++i) missed.Missed();
  EXPECT_EQ(skipped.stale_ticks(), 4);
  EXPECT_EQ(skipped.Missed(), missed.Missed());  // the same point of the hold and ramp
  skipped.Skipped(1'000'000'000);                // bounded: zero past the hold and the ramp
  EXPECT_EQ(skipped.Missed(), Eigen::Vector3d::Zero());
}

TEST(ForceGuardTest, NonFiniteForceIsZeroAtOnce) {
  ForceGuard g(kSettings);
  g.Fresh(Eigen::Vector3d(0, 0, 4));
  EXPECT_EQ(g.Fresh(Eigen::Vector3d(NAN, 0, 0)), Eigen::Vector3d::Zero());
  EXPECT_EQ(g.Missed(), Eigen::Vector3d::Zero());  // nothing unsafe is held
}

TEST(ForceGuardTest, MagnitudeAndSlewAreClamped) {
  ForceGuard g(
      {.hold_ticks = 3, .ramp_ticks = 4, .max_force_n = 5.0, .max_change_n = 1.0, .arm_ticks = 0});
  // 100 N asked: clamped to 5 N, reached at 1 N per tick.
  for (int i = 1; i <= 5; ++i) EXPECT_NEAR(g.Fresh(Eigen::Vector3d(0, 100, 0)).y(), i, 1e-12);
  EXPECT_NEAR(g.Fresh(Eigen::Vector3d(0, 100, 0)).norm(), 5.0, 1e-12);
}

TEST(ForceGuardTest, ArmsOnlyAfterTheForceWasSmallForLong) {
  ForceGuardSettings settings = kSettings;
  settings.arm_below_n = 0.2;
  settings.arm_ticks = 3;
  ForceGuard g(settings);
  // Connected inside the body: 4 N computed, nothing sent.
  for (int i = 0; i < 5; ++i) EXPECT_EQ(g.Fresh(Eigen::Vector3d(0, 0, 4)), Eigen::Vector3d::Zero());
  EXPECT_FALSE(g.armed());
  // Small for 3 ticks in a row (a large one in between starts the count again).
  g.Fresh(Eigen::Vector3d(0, 0, 0.1));
  g.Fresh(Eigen::Vector3d(0, 0, 0.1));
  g.Fresh(Eigen::Vector3d(0, 0, 1.0));
  EXPECT_FALSE(g.armed());
  g.Fresh(Eigen::Vector3d(0, 0, 0.1));
  g.Fresh(Eigen::Vector3d(0, 0, 0.1));
  EXPECT_EQ(g.Fresh(Eigen::Vector3d(0, 0, 0.1)), Eigen::Vector3d(0, 0, 0.1));
  EXPECT_TRUE(g.armed());
  EXPECT_EQ(g.Fresh(Eigen::Vector3d(0, 0, 2)), Eigen::Vector3d(0, 0, 2));
  // A ramp all the way to zero disarms it again.
  for (int i = 0; i < 3 + 4; ++i) g.Missed();
  EXPECT_FALSE(g.armed());
  EXPECT_EQ(g.Fresh(Eigen::Vector3d(0, 0, 2)), Eigen::Vector3d::Zero());
}

TEST(ForceGuardTest, StiffnessIsScaledToTheDeviceLimit) {
  bool clamped = false;
  const Eigen::Matrix3d k = Eigen::Vector3d(-1000, -10, -10).asDiagonal();
  const Eigen::Matrix3d limited = LimitStiffness(k, 400, &clamped);
  EXPECT_TRUE(clamped);
  EXPECT_NEAR(limited(0, 0), -400, 1e-9);
  EXPECT_NEAR(limited(1, 1), -4, 1e-9);
  clamped = false;
  EXPECT_EQ(LimitStiffness(k, 5000, &clamped), k);
  EXPECT_FALSE(clamped);
  EXPECT_EQ(LimitStiffness(Eigen::Matrix3d::Constant(NAN), 5000, &clamped),
            Eigen::Matrix3d::Zero());
}

}  // namespace
}  // namespace hapfem::server
