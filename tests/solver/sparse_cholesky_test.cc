#include "solver/sparse_cholesky.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

#include <Eigen/Dense>

#include "allocation_counter.h"

namespace hapfem {
namespace {

// The 7-point Laplacian on an n^3 grid plus a mass-like diagonal: SPD, sparse, with fill, and
// large enough for CHOLMOD to form supernodes.
Eigen::SparseMatrix<double> GridMatrix(int n, double diagonal) {
  const auto index = [n](int i, int j, int k) { return (i * n + j) * n + k; };
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const int a = index(i, j, k);
        entries.emplace_back(a, a, 6.0 + diagonal);
        if (i + 1 < n) entries.emplace_back(a, index(i + 1, j, k), -1.0);
        if (j + 1 < n) entries.emplace_back(a, index(i, j + 1, k), -1.0);
        if (k + 1 < n) entries.emplace_back(a, index(i, j, k + 1), -1.0);
      }
  for (size_t e = 0, count = entries.size(); e < count; ++e) {
    if (entries[e].row() != entries[e].col())
      entries.emplace_back(entries[e].col(), entries[e].row(), entries[e].value());
  }
  Eigen::SparseMatrix<double> a(n * n * n, n * n * n);
  a.setFromTriplets(entries.begin(), entries.end());
  return a;
}

// One face of the grid (the first n^2 unknowns), as an interface would be.
std::vector<int> Face(int n) {
  std::vector<int> tail;
  for (int a = 0; a < n * n; ++a) tail.push_back(a);
  return tail;
}

class SparseCholeskyTest : public ::testing::Test {
 protected:
  static constexpr int kGrid = 8;
  Eigen::SparseMatrix<double> a_ = GridMatrix(kGrid, 0.1);
  Eigen::MatrixXd dense_inverse_ = Eigen::MatrixXd(a_).inverse();
  Eigen::VectorXd b_ = Eigen::VectorXd::LinSpaced(a_.rows(), -1.0, 2.0);
};

TEST_F(SparseCholeskyTest, SolvesToRoundOff) {
  const SparseCholesky factor(a_);
  SparseCholesky::Workspace w = factor.MakeWorkspace();
  Eigen::VectorXd x(a_.rows());
  factor.Solve(b_, &x, &w);
  EXPECT_LT((a_ * x - b_).norm() / b_.norm(), 1e-13);
}

TEST_F(SparseCholeskyTest, SinglePrecisionFactorLosesOnlyFloatDigits) {
  // Relative error of a single-precision solve: about cond(A) * 2^-24; cond is ~120 here.
  const SparseCholesky factor(a_, {}, FactorPrecision::kSingle);
  SparseCholesky::Workspace w = factor.MakeWorkspace();
  Eigen::VectorXd x(a_.rows());
  factor.Solve(b_, &x, &w);
  const Eigen::VectorXd exact = dense_inverse_ * b_;
  EXPECT_LT((x - exact).norm() / exact.norm(), 1e-5);
}

TEST_F(SparseCholeskyTest, TailDofsAreOrderedLastAndSplitSolveMatchesTheFullSolve) {
  // Forward before the tail, the tail's Schur system by the tail block of the inverse, the rest
  // given the tail: the full solve, with no substitution over the tail's triangle.
  const std::vector<int> tail = Face(kGrid);
  const SparseCholesky factor(a_, tail);
  const Eigen::MatrixXd tail_inverse = factor.TailInverse();
  Eigen::VectorXd c(tail.size()), x(a_.rows()), x_split(a_.rows());
  SparseCholesky::Workspace w = factor.MakeWorkspace();
  factor.ForwardBeforeTail(b_, &w);
  factor.TailOfForward(&c, &w);
  const Eigen::VectorXd x_tail = tail_inverse * c;
  const Eigen::VectorXd exact = dense_inverse_ * b_;
  for (size_t k = 0; k < tail.size(); ++k) EXPECT_NEAR(x_tail[k], exact[tail[k]], 1e-12);
  factor.BackwardGivenTail(x_tail, &x_split, &w);
  factor.Forward(b_, &w);  // each backward substitution uses up w's z
  factor.Backward(&x, &w);
  EXPECT_LT((x - exact).norm() / exact.norm(), 1e-13);
  EXPECT_LT((x_split - exact).norm() / exact.norm(), 1e-13);
}

TEST_F(SparseCholeskyTest, ForwardBeforeTailLeavesTheSchurRightHandSide) {
  // c = b_t - A_tr A_rr^-1 b_r, for double and single factors (single: float digits times
  // cond(A_rr) ~ 120, as a whole single solve).
  const std::vector<int> tail = Face(kGrid);
  std::vector<int> rest;
  for (int k = static_cast<int>(tail.size()); k < a_.rows(); ++k) rest.push_back(k);
  const Eigen::MatrixXd dense(a_);
  const Eigen::MatrixXd a_rr = dense(rest, rest), a_tr = dense(tail, rest);
  const Eigen::VectorXd expected = b_(tail) - a_tr * a_rr.llt().solve(Eigen::VectorXd(b_(rest)));
  for (FactorPrecision precision : {FactorPrecision::kDouble, FactorPrecision::kSingle}) {
    const SparseCholesky factor(a_, tail, precision);
    SparseCholesky::Workspace w = factor.MakeWorkspace();
    Eigen::VectorXd c(tail.size());
    factor.ForwardBeforeTail(b_, &w);
    factor.TailOfForward(&c, &w);
    const double tolerance = precision == FactorPrecision::kDouble ? 1e-13 : 1e-5;
    EXPECT_LT((c - expected).norm() / expected.norm(), tolerance);
  }
}

TEST_F(SparseCholeskyTest, TheRestOfTheSolveFollowsOtherTailValues) {
  // The tail put where a change d of the right-hand side on the tail puts it: the rest of the
  // solution is that of A x = b + d, with no substitution over the tail.
  const std::vector<int> tail = Face(kGrid);
  for (FactorPrecision precision : {FactorPrecision::kDouble, FactorPrecision::kSingle}) {
    const SparseCholesky factor(a_, tail, precision);
    Eigen::VectorXd b_changed = b_;
    for (size_t k = 0; k < tail.size(); ++k) b_changed[tail[k]] += 0.5 - 0.01 * k;
    const Eigen::VectorXd exact_changed = dense_inverse_ * b_changed;
    Eigen::VectorXd x_tail(tail.size()), x(a_.rows());
    for (size_t k = 0; k < tail.size(); ++k) x_tail[k] = exact_changed[tail[k]];
    SparseCholesky::Workspace w = factor.MakeWorkspace();
    factor.Forward(b_, &w);
    factor.BackwardGivenTail(x_tail, &x, &w);
    // Double: round-off; single: float digits times cond(A) ~ 120 (as a whole single solve).
    const double tolerance = precision == FactorPrecision::kDouble ? 1e-13 : 1e-5;
    EXPECT_LT((x - exact_changed).norm() / exact_changed.norm(), tolerance);
  }
}

TEST_F(SparseCholeskyTest, TailInverseIsTheTailBlockOfTheInverse) {
  const std::vector<int> tail = Face(kGrid);
  const Eigen::MatrixXd block = SparseCholesky(a_, tail).TailInverse();
  for (size_t r = 0; r < tail.size(); ++r)
    for (size_t c = 0; c < tail.size(); ++c)
      EXPECT_NEAR(block(r, c), dense_inverse_(tail[r], tail[c]), 1e-13);
}

TEST_F(SparseCholeskyTest, SolvesAllocateNothing) {
  const std::vector<int> tail = Face(kGrid);
  for (FactorPrecision precision : {FactorPrecision::kDouble, FactorPrecision::kSingle}) {
    const SparseCholesky factor(a_, tail, precision);
    Eigen::VectorXd x(a_.rows()), c(tail.size()), x_tail = Eigen::VectorXd::Zero(tail.size());
    SparseCholesky::Workspace w = factor.MakeWorkspace();
    const testing::AllocationScope scope;
    factor.Solve(b_, &x, &w);
    factor.ForwardBeforeTail(b_, &w);
    factor.TailOfForward(&c, &w);
    factor.BackwardGivenTail(x_tail, &x, &w);
    EXPECT_EQ(scope.count(), 0);
  }
}

TEST_F(SparseCholeskyTest, TwoThreadsSolveOnOneFactorEachWithItsWorkspace) {
  // The factor is only read: split solves with different right-hand sides, interleaved on two
  // threads, each give their own answer (under TSan or ASan a shared state would show).
  const std::vector<int> tail = Face(kGrid);
  const SparseCholesky factor(a_, tail, FactorPrecision::kSingle);
  const Eigen::MatrixXd tail_inverse = factor.TailInverse();
  const Eigen::VectorXd b2 = -2.0 * b_;
  Eigen::VectorXd x1(a_.rows()), x2(a_.rows());
  const auto solve = [&](const Eigen::VectorXd& b, Eigen::VectorXd* x) {
    SparseCholesky::Workspace w = factor.MakeWorkspace();
    Eigen::VectorXd c(tail.size());
    for (int i = 0; i < 2000; ++i) {
      factor.ForwardBeforeTail(b, &w);
      factor.TailOfForward(&c, &w);
      factor.BackwardGivenTail(tail_inverse * c, x, &w);
    }
  };
  std::thread other(solve, std::cref(b2), &x2);
  solve(b_, &x1);
  other.join();
  const Eigen::VectorXd exact = dense_inverse_ * b_;
  EXPECT_LT((x1 - exact).norm() / exact.norm(), 1e-5);
  EXPECT_LT((x2 + 2.0 * exact).norm() / (2.0 * exact.norm()), 1e-5);
}

TEST(SparseCholeskyErrorTest, IndefiniteMatrixIsRejected) {
  Eigen::SparseMatrix<double> a = GridMatrix(3, 0.0);
  a.coeffRef(4, 4) = -10.0;
  EXPECT_THROW(SparseCholesky{a}, std::runtime_error);
}

}  // namespace
}  // namespace hapfem
