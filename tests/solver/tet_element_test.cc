#include "solver/tet_element.h"

#include <random>

#include <gtest/gtest.h>

#include "solver/box_mesh.h"
#include "solver/fem_model.h"

namespace hapfem {
namespace {

// Eigenvalues / forces below this fraction of the largest stiffness eigenvalue count as zero:
// the element matrix is built in double precision from O(1) products, so round-off is ~1e-15.
constexpr double kZeroRelative = 1e-10;

const Material kRubber{1e6, 0.3, 1000.0};

// An irregular, positively oriented tet (fixed numbers, no symmetry to hide mistakes).
std::array<Vec3, 4> IrregularTet() {
  return {Vec3(0.01, -0.02, 0.0), Vec3(0.13, 0.01, 0.02), Vec3(0.03, 0.11, -0.01),
          Vec3(0.02, 0.03, 0.09)};
}

TetElement BuildIrregular() {
  return BuildTetElement({0, 1, 2, 3}, IrregularTet(), ToLame(kRubber));
}

TEST(TetElementTest, StiffnessIsSymmetricPsdWithExactlySixZeroModes) {
  const TetElement e = BuildIrregular();
  ASSERT_GT(e.volume_m3, 0);
  EXPECT_LE((e.stiffness - e.stiffness.transpose()).norm(), kZeroRelative * e.stiffness.norm());
  const Eigen::SelfAdjointEigenSolver<Mat12> eig(e.stiffness);
  const double largest = eig.eigenvalues().maxCoeff();
  int zeros = 0;
  for (int i = 0; i < 12; ++i) {
    EXPECT_GT(eig.eigenvalues()[i], -kZeroRelative * largest);
    zeros += std::abs(eig.eigenvalues()[i]) < kZeroRelative * largest;
  }
  EXPECT_EQ(zeros, 6);  // 3 translations + 3 infinitesimal rotations
}

TEST(TetElementTest, RigidTranslationAndInfinitesimalRotationGiveZeroForce) {
  const TetElement e = BuildIrregular();
  const std::array<Vec3, 4> x = IrregularTet();
  const double scale = e.stiffness.norm();
  const Vec3 translation(0.3, -0.2, 0.5);
  const Vec3 omega(0.7, 0.1, -0.4);  // u = omega x X: first-order rotation
  Vec12 u_translation, u_rotation;
  for (int a = 0; a < 4; ++a) {
    u_translation.segment<3>(3 * a) = translation;
    u_rotation.segment<3>(3 * a) = omega.cross(x[a]);
  }
  EXPECT_LE((e.stiffness * u_translation).norm(), kZeroRelative * scale * translation.norm());
  EXPECT_LE((e.stiffness * u_rotation).norm(), kZeroRelative * scale * omega.norm());
}

TEST(TetElementTest, LinearDisplacementFieldGivesItsConstantStrain) {
  // Patch test on a whole mesh: u = G X + c gives every element the strain sym(G), and the
  // assembled force K u vanishes at every interior node.
  const TetMesh mesh = GenerateBoxMesh({{3, 3, 3}, Vec3(0.3, 0.2, 0.25), Vec3::Zero(), 5});
  const FemModel model(mesh, kRubber, {}, {});
  Mat3 g;
  g << 0.01, 0.02, -0.005, 0.003, -0.015, 0.007, 0.004, 0.001, 0.02;
  const Vec3 c(0.1, -0.3, 0.2);
  Eigen::VectorXd u(model.num_dofs());
  for (int i = 0; i < model.num_nodes(); ++i) NodeOf(u, i) = g * mesh.rest_positions()[i] + c;
  const Mat3 strain = 0.5 * (g + g.transpose());
  Eigen::Matrix<double, 6, 1> expected;
  expected << strain(0, 0), strain(1, 1), strain(2, 2), 2 * strain(0, 1), 2 * strain(1, 2),
      2 * strain(0, 2);

  Eigen::VectorXd force = Eigen::VectorXd::Zero(model.num_dofs());
  for (const TetElement& e : model.elements()) {
    const Vec12 ue = GatherElement(e, u);
    EXPECT_LE((BuildStrainDisplacement(e.grad_n) * ue - expected).norm(), 1e-12);
    const Vec12 fe = e.stiffness * ue;
    for (int a = 0; a < 4; ++a) NodeOf(force, e.nodes[a]) += fe.segment<3>(3 * a);
  }
  const double typical_force = kRubber.youngs_modulus_pa * expected.norm() * 0.1 * 0.1;
  for (int i = 0; i < model.num_nodes(); ++i) {
    const Vec3& p = mesh.rest_positions()[i];
    const bool interior =
        (p.array() > 1e-9).all() && (p.array() < Vec3(0.3, 0.2, 0.25).array() - 1e-9).all();
    if (interior) {
      EXPECT_LE(NodeOf(force, i).norm(), 1e-9 * typical_force) << "node " << i;
    }
  }
}

TEST(TetElementTest, LumpedMassSumsToDensityTimesVolume) {
  const TetElement e = BuildIrregular();
  EXPECT_DOUBLE_EQ(4 * LumpedNodeMass(e, kRubber.density_kg_per_m3),
                   kRubber.density_kg_per_m3 * e.volume_m3);
  const TetMesh mesh = GenerateBoxMesh({{4, 2, 3}, Vec3(0.4, 0.1, 0.2), Vec3::Zero(), 6});
  const FemModel model(mesh, kRubber, {}, {});
  EXPECT_NEAR(model.total_mass_kg(), kRubber.density_kg_per_m3 * 0.4 * 0.1 * 0.2, 1e-12);
}

TEST(TetElementTest, ShapeFunctionGradientsReproduceLinearFields) {
  // sum_a N_a,j X_a,i = delta_ij: the gradients differentiate the coordinates exactly.
  const TetElement e = BuildIrregular();
  const std::array<Vec3, 4> x = IrregularTet();
  Mat3 sum = Mat3::Zero();
  for (int a = 0; a < 4; ++a) sum += x[a] * e.grad_n[a].transpose();
  EXPECT_LE((sum - Mat3::Identity()).norm(), 1e-12);
}

}  // namespace
}  // namespace hapfem
