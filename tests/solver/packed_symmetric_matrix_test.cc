#include "solver/packed_symmetric_matrix.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "allocation_counter.h"

namespace hapfem {
namespace {

TEST(PackedSymmetricMatrixTest, MultipliesAsTheFullMatrixToFloatRoundOff) {
  // Sizes around the panel (4 columns) and chunk (8 rows) boundaries: a narrow last panel, a
  // panel with nothing below, whole chunks only, chunks and rows left over.
  for (int n : {1, 2, 3, 4, 5, 7, 12, 13, 19, 243}) {
    const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n);
    const Eigen::MatrixXd symmetric = a + a.transpose();
    const PackedSymmetricMatrix packed(symmetric);
    ASSERT_EQ(packed.size(), n);
    const Eigen::VectorXf x = Eigen::VectorXf::Random(n);
    Eigen::VectorXf y(n);
    packed.Multiply(x, &y);
    const Eigen::VectorXd exact = symmetric * x.cast<double>();
    // Float entries and sums of n products: a few float epsilons times sqrt(n) of the scale.
    EXPECT_LT((y.cast<double>() - exact).norm(), 1e-6 * n * (1.0 + exact.norm())) << n;
  }
}

TEST(PackedSymmetricMatrixTest, ReadsOnlyTheLowerTriangle) {
  Eigen::MatrixXd a(2, 2);
  a << 2.0, 99.0, 3.0, 5.0;  // the 99 above the diagonal is never read
  const PackedSymmetricMatrix packed(a);
  Eigen::VectorXf y(2);
  packed.Multiply(Eigen::Vector2f(1.0f, 10.0f), &y);
  EXPECT_FLOAT_EQ(y[0], 2.0f + 30.0f);
  EXPECT_FLOAT_EQ(y[1], 3.0f + 50.0f);
}

TEST(PackedSymmetricMatrixTest, MultiplyAllocatesNothing) {
  const PackedSymmetricMatrix packed(Eigen::MatrixXd::Identity(50, 50));
  const Eigen::VectorXf x = Eigen::VectorXf::Ones(50);
  Eigen::VectorXf y(50);
  const testing::AllocationScope scope;
  packed.Multiply(x, &y);
  EXPECT_EQ(scope.count(), 0);
  EXPECT_FLOAT_EQ(y.sum(), 50.0f);
}

}  // namespace
}  // namespace hapfem
