#include "server/force_guard.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hapfem::server {
namespace {

const ForceGuardSettings kSettings{/*hold_ticks=*/3, /*ramp_ticks=*/4, /*max_force_n=*/5.0,
                                   /*max_change_n=*/10.0};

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

TEST(ForceGuardTest, NonFiniteForceIsZeroAtOnce) {
  ForceGuard g(kSettings);
  g.Fresh(Eigen::Vector3d(0, 0, 4));
  EXPECT_EQ(g.Fresh(Eigen::Vector3d(NAN, 0, 0)), Eigen::Vector3d::Zero());
  EXPECT_EQ(g.Missed(), Eigen::Vector3d::Zero());  // nothing unsafe is held
}

TEST(ForceGuardTest, MagnitudeAndSlewAreClamped) {
  ForceGuard g({3, 4, 5.0, 1.0});
  // 100 N asked: clamped to 5 N, reached at 1 N per tick.
  for (int i = 1; i <= 5; ++i) EXPECT_NEAR(g.Fresh(Eigen::Vector3d(0, 100, 0)).y(), i, 1e-12);
  EXPECT_NEAR(g.Fresh(Eigen::Vector3d(0, 100, 0)).norm(), 5.0, 1e-12);
}

}  // namespace
}  // namespace hapfem::server
