#include "solver/corotated_element.h"

#include <random>

#include <gtest/gtest.h>

#include "solver/polar_decomposition.h"

namespace hapfem {
namespace {

const Material kRubber{1e6, 0.3, 1000.0};

std::array<Vec3, 4> RestTet() {
  return {Vec3(0.01, -0.02, 0.0), Vec3(0.13, 0.01, 0.02), Vec3(0.03, 0.11, -0.01),
          Vec3(0.02, 0.03, 0.09)};
}

Vec12 Flatten(const std::array<Vec3, 4>& x) {
  Vec12 v;
  for (int a = 0; a < 4; ++a) v.segment<3>(3 * a) = x[a];
  return v;
}

Vec12 Force(const TetElement& e, const Vec12& x, const Vec12& rest, double* energy_j) {
  Mat3 f = Mat3::Zero();
  for (int a = 0; a < 4; ++a) f += x.segment<3>(3 * a) * e.grad_n[a].transpose();
  return CorotatedElementForce(e, PolarRotation(f), x, rest, energy_j);
}

Vec12 Force(const TetElement& e, const Vec12& x, const Vec12& rest) {
  double energy_j = 0.0;
  return Force(e, x, rest, &energy_j);
}

double Energy(const TetElement& e, const Vec12& x, const Vec12& rest) {
  double energy_j = 0.0;
  Force(e, x, rest, &energy_j);
  return energy_j;
}

// A large rotation plus a 10-20% stretch and shear of the rest tet.
Vec12 DeformedTet() {
  Mat3 deformation;
  deformation << 1.15, 0.1, -0.05, 0.02, 0.9, 0.12, -0.08, 0.03, 1.1;
  const Mat3 rotation =
      Eigen::AngleAxisd(1.1, Vec3(0.2, -0.5, 0.8).normalized()).toRotationMatrix();
  Vec12 x;
  for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = rotation * deformation * RestTet()[a];
  return x;
}

TEST(CorotatedElementTest, ForceIsTheNegativeGradientOfTheEnergy) {
  // The static mode's line search relies on it (docs/SOLVER.md, static mode).
  const std::array<Vec3, 4> rest_nodes = RestTet();
  const TetElement e = BuildTetElement({0, 1, 2, 3}, rest_nodes, ToLame(kRubber));
  const Vec12 rest = Flatten(rest_nodes), x = DeformedTet();
  // Central differences: error O(h^2) ~ 1e-10 relative for h = 1e-6 m on 0.1 m elements.
  const double h = 1e-6;
  Vec12 gradient;
  for (int j = 0; j < 12; ++j) {
    Vec12 dx = Vec12::Zero();
    dx[j] = h;
    gradient[j] = (Energy(e, x + dx, rest) - Energy(e, x - dx, rest)) / (2 * h);
  }
  const Vec12 force = Force(e, x, rest);
  EXPECT_LE((force + gradient).norm(), 1e-6 * force.norm());
}

TEST(CorotatedElementTest, TangentStiffnessMatchesFiniteDifferencesOfTheForce) {
  const std::array<Vec3, 4> rest_nodes = RestTet();
  const TetElement e = BuildTetElement({0, 1, 2, 3}, rest_nodes, ToLame(kRubber));
  const Vec12 rest = Flatten(rest_nodes), x = DeformedTet();

  Mat3 f = Mat3::Zero();
  for (int a = 0; a < 4; ++a) f += x.segment<3>(3 * a) * e.grad_n[a].transpose();
  const Mat12 tangent = CorotatedTangentStiffness(e, PolarRotation(f), x, rest);
  // Central differences: error O(h^2) ~ 1e-10 relative for h = 1e-6 m on 0.1 m elements.
  const double h = 1e-6;
  Mat12 numeric;
  for (int j = 0; j < 12; ++j) {
    Vec12 dx = Vec12::Zero();
    dx[j] = h;
    numeric.col(j) = -(Force(e, x + dx, rest) - Force(e, x - dx, rest)) / (2 * h);
  }
  EXPECT_LE((tangent - numeric).norm(), 1e-6 * numeric.norm());
  // The warped stiffness alone misses the rotation term by far more than that.
  EXPECT_GT((WarpedStiffness(e, PolarRotation(f)) - numeric).norm(), 1e-3 * numeric.norm());
}

}  // namespace
}  // namespace hapfem
