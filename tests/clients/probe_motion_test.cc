#include "clients/probe_motion.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace hapfem::client {
namespace {

TEST(ProbeMotionTest, PokeGoesDownByTheDepthAndBackOncePerPeriod) {
  MotionSettings s;
  s.kind = "poke";
  s.depth_m = 0.01;
  s.period_s = 2.0;
  ProbeMotion m(s);
  EXPECT_NEAR((m.At(0.0) - s.centre_m).norm(), 0.0, 1e-12);
  EXPECT_NEAR(m.At(1.0).z(), s.centre_m.z() - 0.01, 1e-12);
  EXPECT_NEAR((m.At(2.0) - s.centre_m).norm(), 0.0, 1e-12);
}

TEST(ProbeMotionTest, CircleKeepsItsRadiusAndDepth) {
  MotionSettings s;
  s.kind = "circle";
  ProbeMotion m(s);
  for (double t : {0.0, 0.3, 1.1, 1.9}) {
    const Eigen::Vector3d p = m.At(t) - s.centre_m;
    EXPECT_NEAR(std::hypot(p.x(), p.y()), s.radius_m, 1e-12);
    EXPECT_NEAR(p.z(), -s.depth_m, 1e-12);
  }
}

TEST(ProbeMotionTest, WalkStaysInItsBoxAndRepeatsForASeed) {
  MotionSettings s;
  s.kind = "walk";
  ProbeMotion a(s), b(s);
  for (int i = 1; i <= 5000; ++i) {
    const Eigen::Vector3d p = a.At(i * 1e-3);
    EXPECT_EQ(p, b.At(i * 1e-3));
    EXPECT_LE(std::abs(p.x() - s.centre_m.x()), s.radius_m + 1e-12);
    EXPECT_LE(std::abs(p.y() - s.centre_m.y()), s.radius_m + 1e-12);
    EXPECT_LE(p.z(), s.centre_m.z() + 1e-12);
    EXPECT_GE(p.z(), s.centre_m.z() - s.depth_m - 1e-12);
  }
}

TEST(ProbeMotionTest, ReplayInterpolatesAndLoops) {
  const std::string path = testing::TempDir() + "poses.txt";
  std::ofstream(path) << "# t x y z\n0 0 0 0\n1 1 0 0\n2 1 1 0  # a comment\n";
  MotionSettings s;
  s.kind = "replay";
  s.replay_file = path;
  ProbeMotion m(s);
  EXPECT_NEAR(m.At(0.5).x(), 0.5, 1e-12);
  EXPECT_NEAR(m.At(1.5).y(), 0.5, 1e-12);
  EXPECT_NEAR(m.At(2.5).x(), 0.5, 1e-12);  // looped: 2.5 s is 0.5 s into the file
  std::remove(path.c_str());
}

TEST(ProbeMotionTest, BadInputIsAnErrorNamingWhatAndWhere) {
  MotionSettings s;
  s.kind = "wiggle";
  EXPECT_THROW(ProbeMotion{s}, std::runtime_error);
  const std::string path = testing::TempDir() + "bad_poses.txt";
  std::ofstream(path) << "0 0 0 0\n1 1 nan 0\n";
  s.kind = "replay";
  s.replay_file = path;
  try {
    ProbeMotion m(s);
    FAIL() << "a bad line was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad_poses.txt:2"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
  s.replay_file = "/nonexistent/poses.txt";
  EXPECT_THROW(ProbeMotion{s}, std::runtime_error);
}

}  // namespace
}  // namespace hapfem::client

namespace hapfem::client {
namespace {

TEST(ParsePointTest, TakesThreeFiniteNumbersAndNothingElse) {
  ASSERT_TRUE(ParsePoint("0.2,0,0.07"));
  EXPECT_EQ(*ParsePoint("0.2,0,0.07"), Eigen::Vector3d(0.2, 0, 0.07));
  EXPECT_FALSE(ParsePoint("0.2,0"));
  EXPECT_FALSE(ParsePoint("0.2,0,0.07,1"));
  EXPECT_FALSE(ParsePoint("nan,0,0"));
  EXPECT_FALSE(ParsePoint("x,y,z"));
}

}  // namespace
}  // namespace hapfem::client
