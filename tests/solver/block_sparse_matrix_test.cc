#include "solver/block_sparse_matrix.h"

#include <gtest/gtest.h>

#include "solver/box_mesh.h"
#include "solver/fem_model.h"

namespace hapfem {
namespace {

TEST(BlockSparseMatrixTest, AssemblyAndProductMatchDenseAssembly) {
  const FemModel model(GenerateBoxMesh({{3, 2, 2}, Vec3(0.3, 0.2, 0.2), Vec3::Zero(), 5}),
                       {1e5, 0.3, 1000}, {}, {});
  BlockSparseMatrix3 a(model.mesh());
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(model.num_dofs(), model.num_dofs());
  for (int t = 0; t < model.mesh().num_tets(); ++t) {
    const TetElement& e = model.elements()[t];
    a.AddElementMatrix(t, e.stiffness);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        dense.block<3, 3>(3 * e.nodes[i], 3 * e.nodes[j]) += e.stiffness.block<3, 3>(3 * i, 3 * j);
  }
  for (int i = 0; i < model.num_nodes(); ++i) {
    a.AddToDiagonal(i, 2.0);
    dense.block<3, 3>(3 * i, 3 * i).diagonal().array() += 2.0;
  }
  EXPECT_LE((a.ToDense() - dense).norm(), 1e-12 * dense.norm());
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(model.num_dofs(), -1.0, 2.0);
  Eigen::VectorXd y(model.num_dofs());
  a.Multiply(x, &y);
  EXPECT_LE((y - dense * x).norm(), 1e-12 * (dense * x).norm());
}

}  // namespace
}  // namespace hapfem
