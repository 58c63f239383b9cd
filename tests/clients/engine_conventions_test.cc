// The C API's engine conventions (hapfem_client.h, "Engine conventions"): Unity's and Unreal's
// frames to and from the server's, against hand-computed cases and as properties.
#include <hapfem/hapfem_client.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace hapfem::client {
namespace {

constexpr double kExact = 1e-15;  // relabelling and scaling by 100 lose at most an ulp or so
const double kHalfSqrt2 = std::sqrt(0.5);

// Rotates v by the unit quaternion (w, x, y, z): the Hamilton product, as Unity's
// Quaternion * Vector3 and Unreal's FQuat::RotateVector compute it.
Eigen::Vector3d Rotate(double w, double x, double y, double z, const Eigen::Vector3d& v) {
  return Eigen::Quaterniond(w, x, y, z) * v;
}

Eigen::Vector3d FromUnity(const Eigen::Vector3d& u) {
  Eigen::Vector3d h;
  hapfem_vector_from_unity(u.data(), h.data());
  return h;
}

Eigen::Vector3d FromUnreal(const Eigen::Vector3d& u) {
  Eigen::Vector3d h;
  hapfem_direction_from_unreal(u.data(), h.data());
  return h;
}

TEST(EngineConventionsTest, UnityPositionsSwapYAndZ) {
  const double unity[3] = {1.0, 2.0, 3.0};  // x right, y up, z forward, m
  double hapfem[3], back[3];
  hapfem_vector_from_unity(unity, hapfem);
  EXPECT_EQ(hapfem[0], 1.0);
  EXPECT_EQ(hapfem[1], 3.0);
  EXPECT_EQ(hapfem[2], 2.0);  // Unity's up is the server's z
  hapfem_vector_to_unity(hapfem, back);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(back[i], unity[i]);
}

TEST(EngineConventionsTest, AUnityYawOfNinetyDegreesIsATurnOfMinusNinetyAboutZ) {
  // Quaternion.Euler(0, 90, 0) = (x 0, y sin 45, z 0, w cos 45): turns Unity's right (1, 0, 0)
  // to (0, 0, -1). The server's right is (1, 0, 0) too, and Unity's (0, 0, -1) is its
  // (0, -1, 0): a turn of -90 degrees about z, (w, x, y, z) = (cos 45, 0, 0, -sin 45).
  const double unity[4] = {0.0, kHalfSqrt2, 0.0, kHalfSqrt2};
  double q[4];
  hapfem_rotation_from_unity(unity, q);
  EXPECT_NEAR(q[0], kHalfSqrt2, kExact);
  EXPECT_NEAR(q[1], 0.0, kExact);
  EXPECT_NEAR(q[2], 0.0, kExact);
  EXPECT_NEAR(q[3], -kHalfSqrt2, kExact);
  const Eigen::Vector3d turned = Rotate(q[0], q[1], q[2], q[3], Eigen::Vector3d(1, 0, 0));
  EXPECT_TRUE(turned.isApprox(Eigen::Vector3d(0, -1, 0), 1e-12)) << turned.transpose();
  EXPECT_TRUE(turned.isApprox(FromUnity(Eigen::Vector3d(0, 0, -1)), 1e-12));
}

TEST(EngineConventionsTest, UnrealPositionsFlipYAndScaleCentimetresToMetres) {
  const double unreal_cm[3] = {100.0, 200.0, -300.0};  // x forward, y right, z up, cm
  double hapfem_m[3], back[3];
  hapfem_position_from_unreal(unreal_cm, hapfem_m);
  EXPECT_NEAR(hapfem_m[0], 1.0, kExact);
  EXPECT_NEAR(hapfem_m[1], -2.0, kExact);
  EXPECT_NEAR(hapfem_m[2], -3.0, kExact);
  hapfem_position_to_unreal(hapfem_m, back);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], unreal_cm[i], 1e-12);
  const double force_n[3] = {0.0, 0.0, 2.0};  // directions are not scaled
  double unreal_force[3];
  hapfem_direction_to_unreal(force_n, unreal_force);
  EXPECT_EQ(unreal_force[0], 0.0);
  EXPECT_EQ(unreal_force[1], 0.0);
  EXPECT_EQ(unreal_force[2], 2.0);
}

TEST(EngineConventionsTest, AnUnrealYawOfNinetyDegreesIsATurnOfMinusNinetyAboutZ) {
  // FRotator(0, 90, 0).Quaternion() = (x 0, y 0, z sin 45, w cos 45): turns forward (1, 0, 0)
  // to right (0, 1, 0), which is the server's (0, -1, 0).
  const double unreal[4] = {0.0, 0.0, kHalfSqrt2, kHalfSqrt2};
  double q[4];
  hapfem_rotation_from_unreal(unreal, q);
  EXPECT_NEAR(q[0], kHalfSqrt2, kExact);
  EXPECT_NEAR(q[3], -kHalfSqrt2, kExact);
  const Eigen::Vector3d turned = Rotate(q[0], q[1], q[2], q[3], Eigen::Vector3d(1, 0, 0));
  EXPECT_TRUE(turned.isApprox(FromUnreal(Eigen::Vector3d(0, 1, 0)), 1e-12)) << turned.transpose();
}

TEST(EngineConventionsTest, ConvertingCommutesWithRotatingAndRoundTripsForAnyRotation) {
  std::mt19937 random(20261218);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond engine =
        Eigen::Quaterniond(normal(random), normal(random), normal(random), normal(random))
            .normalized();
    const Eigen::Vector3d v(normal(random), normal(random), normal(random));
    const double xyzw[4] = {engine.x(), engine.y(), engine.z(), engine.w()};
    const Eigen::Vector3d rotated = engine * v;  // in the engine's frame
    double q[4], back[4];

    hapfem_rotation_from_unity(xyzw, q);
    EXPECT_TRUE(Rotate(q[0], q[1], q[2], q[3], FromUnity(v)).isApprox(FromUnity(rotated), 1e-12));
    hapfem_rotation_to_unity(q, back);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(back[k], xyzw[k]);

    hapfem_rotation_from_unreal(xyzw, q);
    EXPECT_TRUE(Rotate(q[0], q[1], q[2], q[3], FromUnreal(v)).isApprox(FromUnreal(rotated), 1e-12));
    hapfem_rotation_to_unreal(q, back);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(back[k], xyzw[k]);
  }
}

TEST(EngineConventionsTest, AConversionMayWriteInPlace) {
  double v[3] = {1.0, 2.0, 3.0};
  hapfem_vector_from_unity(v, v);
  EXPECT_EQ(v[1], 3.0);
  EXPECT_EQ(v[2], 2.0);
  double q[4] = {0.1, 0.2, 0.3, 0.9};
  hapfem_rotation_from_unreal(q, q);
  EXPECT_EQ(q[0], 0.9);
  EXPECT_EQ(q[1], -0.1);
  EXPECT_EQ(q[2], 0.2);
  EXPECT_EQ(q[3], -0.3);
}

}  // namespace
}  // namespace hapfem::client
