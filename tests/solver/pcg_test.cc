#include "solver/pcg.h"

#include <gtest/gtest.h>

#include "solver/box_mesh.h"
#include "solver/fem_model.h"

namespace hapfem {
namespace {

TEST(PcgTest, SolvesTheFreeBlockAndZeroesFixedNodes) {
  const FemModel model(GenerateBoxMesh({{4, 2, 2}, Vec3(0.4, 0.1, 0.1), Vec3::Zero(), 6}),
                       {1e5, 0.3, 1000}, {}, {});
  BlockSparseMatrix3 a(model.mesh());
  for (int t = 0; t < model.mesh().num_tets(); ++t)
    a.AddElementMatrix(t, model.elements()[t].stiffness);
  std::vector<uint8_t> fixed(model.num_nodes(), 0);
  for (int i = 0; i < model.num_nodes(); ++i)
    fixed[i] = model.mesh().rest_positions()[i].x() < 1e-9;

  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(model.num_dofs(), -1.0, 1.0);
  Eigen::VectorXd x = Eigen::VectorXd::Ones(model.num_dofs());  // nonzero guess, also on fixed
  PcgSolver pcg(model.num_nodes());
  const PcgResult r = pcg.Solve(a, b, fixed, {1e-12, 5000}, &x);
  ASSERT_TRUE(r.converged);

  // Reference: dense solve of the free block.
  std::vector<int> free_dofs;
  for (int i = 0; i < model.num_nodes(); ++i)
    if (!fixed[i])
      for (int k = 0; k < 3; ++k) free_dofs.push_back(3 * i + k);
  const Eigen::MatrixXd dense = a.ToDense();
  const int n = static_cast<int>(free_dofs.size());
  Eigen::MatrixXd k_ff(n, n);
  Eigen::VectorXd b_f(n);
  for (int i = 0; i < n; ++i) {
    b_f[i] = b[free_dofs[i]];
    for (int j = 0; j < n; ++j) k_ff(i, j) = dense(free_dofs[i], free_dofs[j]);
  }
  const Eigen::VectorXd expected = k_ff.ldlt().solve(b_f);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(x[free_dofs[i]], expected[i], 1e-8 * expected.norm());
  for (int i = 0; i < model.num_nodes(); ++i)
    if (fixed[i]) {
      EXPECT_EQ(NodeOf(x, i).norm(), 0.0);
    }
}

TEST(PcgTest, ZeroRightHandSideGivesZeroWithoutIterating) {
  const FemModel model(GenerateBoxMesh({{1, 1, 1}, Vec3(1, 1, 1), Vec3::Zero(), 5}),
                       {1e5, 0.3, 1000}, {}, {});
  BlockSparseMatrix3 a(model.mesh());
  for (int i = 0; i < model.num_nodes(); ++i) a.AddToDiagonal(i, 1.0);
  Eigen::VectorXd x = Eigen::VectorXd::Ones(model.num_dofs());
  const PcgResult r = PcgSolver(model.num_nodes())
                          .Solve(a, Eigen::VectorXd::Zero(model.num_dofs()),
                                 std::vector<uint8_t>(model.num_nodes(), 0), {}, &x);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(x.norm(), 0.0);
}

}  // namespace
}  // namespace hapfem
