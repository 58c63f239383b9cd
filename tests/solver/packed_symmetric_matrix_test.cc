#include "solver/packed_symmetric_matrix.h"

#include <gtest/gtest.h>

#include <cmath>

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
    const PackedSymmetricMatrix<float> packed(symmetric);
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
  const PackedSymmetricMatrix<float> packed(a);
  Eigen::VectorXf y(2);
  packed.Multiply(Eigen::Vector2f(1.0f, 10.0f), &y);
  EXPECT_FLOAT_EQ(y[0], 2.0f + 30.0f);
  EXPECT_FLOAT_EQ(y[1], 3.0f + 50.0f);
}

#ifdef __F16C__
TEST(PackedSymmetricMatrixTest, HalfEntriesMultiplyToHalfRoundOffAtAnyScale) {
  // Entries keep 11 significant bits of the largest one (stored divided by it): the product is
  // within 2^-11 of the largest entry times |x|_1 per row. Scales 1e-9 and 1e9 lie outside
  // half's range (6e-5 .. 65504) unless the matrix is scaled.
  for (double scale : {1e-9, 1.0, 1e9}) {
    for (int n : {1, 3, 4, 12, 13, 19, 243}) {
      const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n);
      const Eigen::MatrixXd symmetric = scale * (a + a.transpose());
      const PackedSymmetricMatrix<Eigen::half> packed(symmetric);
      const Eigen::VectorXf x = Eigen::VectorXf::Random(n);
      Eigen::VectorXf y(n);
      packed.Multiply(x, &y);
      const Eigen::VectorXd exact = symmetric * x.cast<double>();
      const double bound = std::ldexp(1.0, -11) * symmetric.cwiseAbs().maxCoeff() *
                           x.cast<double>().cwiseAbs().sum();
      EXPECT_LE((y.cast<double>() - exact).cwiseAbs().maxCoeff(), bound) << scale << " " << n;
    }
  }
}

TEST(PackedSymmetricMatrixTest, HalfReadsOnlyTheLowerTriangle) {
  Eigen::MatrixXd a(2, 2);
  a << 2.0, 99.0, 1.0, 4.0;  // 99 would set the scale if it were read; / 4 the rest is exact
  const PackedSymmetricMatrix<Eigen::half> packed(a);
  Eigen::VectorXf y(2);
  packed.Multiply(Eigen::Vector2f(1.0f, 10.0f), &y);
  EXPECT_FLOAT_EQ(y[0], 2.0f + 10.0f);
  EXPECT_FLOAT_EQ(y[1], 1.0f + 40.0f);
}
#endif

TEST(PackedSymmetricMatrixTest, MultiplyAllocatesNothing) {
  const PackedSymmetricMatrix<float> packed(Eigen::MatrixXd::Identity(50, 50));
  const Eigen::VectorXf x = Eigen::VectorXf::Ones(50);
  Eigen::VectorXf y(50);
  const testing::AllocationScope scope;
  packed.Multiply(x, &y);
  EXPECT_EQ(scope.count(), 0);
  EXPECT_FLOAT_EQ(y.sum(), 50.0f);
}

}  // namespace
}  // namespace hapfem
