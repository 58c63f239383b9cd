#include "solver/polar_decomposition.h"

#include <random>

#include <gtest/gtest.h>

namespace hapfem {
namespace {

constexpr double kTolerance = 1e-12;  // double-precision SVD of O(1) matrices

void ExpectProperRotation(const Mat3& r) {
  EXPECT_LE((r.transpose() * r - Mat3::Identity()).norm(), kTolerance);
  EXPECT_NEAR(r.determinant(), 1.0, kTolerance);
}

TEST(PolarDecompositionTest, RecoversRotationTimesSymmetricStretch) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Mat3 r =
        Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    Mat3 a = Mat3::NullaryExpr([&] { return u(rng); });
    const Mat3 s = a * a.transpose() + 0.1 * Mat3::Identity();  // symmetric positive definite
    const Mat3 extracted = PolarRotation(r * s);
    ExpectProperRotation(extracted);
    EXPECT_LE((extracted - r).norm(), 1e-9);
  }
}

TEST(PolarDecompositionTest, ReflectionAndFlatMatricesGiveProperRotations) {
  const Mat3 reflection = Eigen::Vector3d(1.0, 1.0, -0.5).asDiagonal();
  ExpectProperRotation(PolarRotation(reflection));
  EXPECT_LE((PolarRotation(reflection) - Mat3::Identity()).norm(), kTolerance);
  const Mat3 flat = Eigen::Vector3d(2.0, 1.0, 0.0).asDiagonal();
  ExpectProperRotation(PolarRotation(flat));
  ExpectProperRotation(PolarRotation(Mat3::Zero()));
}

}  // namespace
}  // namespace hapfem
