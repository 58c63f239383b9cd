#pragma once
// Sparse Cholesky factor of a constant SPD matrix: CHOLMOD (SuiteSparse) orders and factors it
// in supernodal mode once; the substitutions are ours, on a copy of the supernodes, with
// Eigen's dense kernels. They allocate nothing, call no BLAS (so concurrent solves on
// different factors are safe whatever BLAS CHOLMOD was linked with) and can keep the factor in
// single precision.
//
// "Tail" DOFs can be ordered last. Then the forward substitution over the other columns leaves
// on the tail the right-hand side of its Schur complement, whose inverse is the tail block of
// A^-1 (TailInverse), and the rest of the solution depends only on the tail's values and the
// rest of the forward result. The grouped solver's interface DOFs are its tail: it needs their
// values before the bind, and after the bind, which sets their final values, the rest of the
// solution (docs/SOLVER.md).

#include <memory>
#include <vector>

#include <Eigen/SparseCore>

namespace hapfem {

enum class FactorPrecision { kDouble, kSingle };

class SparseCholesky {
 public:
  /// Factors A = P^T L L^T P (A symmetric positive definite; only its lower triangle is read),
  /// with the DOFs in `tail` ordered after all others, in their given order (the better of AMD
  /// and METIS on the rest, then the tail).
  /// @throws std::runtime_error if A is not positive definite or CHOLMOD fails.
  explicit SparseCholesky(const Eigen::SparseMatrix<double>& a, const std::vector<int>& tail = {},
                          FactorPrecision precision = FactorPrecision::kDouble);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  int size() const;
  /// Nonzeros stored in L.
  int64_t factor_nonzeros() const;

  /// What one solve writes: the forward-substitution state z and the supernodes' scratch, in
  /// the factor's precision. The factor itself is only read, so any
  /// number of solves may run on one factor at once, each with a workspace of its own.
  class Workspace {
   public:
    Workspace() = default;

   private:
    friend class SparseCholesky;
    Eigen::VectorXd z_d, gather_d;
    Eigen::VectorXf z_f, gather_f;
  };
  /// A workspace sized for this factor. Allocates: load time.
  Workspace MakeWorkspace() const;

  // All operations below are realtime-safe (no allocation) and only read the factor; they
  // write `w` (made by this factor's MakeWorkspace), which one thread at a time may use.

  /// x = A^-1 b. x must not alias b.
  void Solve(const Eigen::VectorXd& b, Eigen::VectorXd* x, Workspace* w) const;

  /// Split solve, in this order per right-hand side: Forward(b), then Backward(&x); or
  /// ForwardBeforeTail(b), then BackwardGivenTail with the tail's values (either backward
  /// substitution uses up w's z).
  /// Forward: z = L^-1 P b, kept in w.
  void Forward(const Eigen::VectorXd& b, Workspace* w) const;
  /// The forward substitution of b over the columns before the tail only, kept in w. The tail
  /// of z then holds c = b_t - A_tr A_rr^-1 b_r, the right-hand side of the tail's Schur
  /// complement, so the solution at the tail is TailInverse() c, with no substitution over the
  /// tail's dense triangle.
  void ForwardBeforeTail(const Eigen::VectorXd& b, Workspace* w) const;
  /// The tail of w's z, in the tail's order (after ForwardBeforeTail: c).
  void TailOfForward(Eigen::VectorXd* c, Workspace* w) const;
  /// x = P^T L^-T z.
  void Backward(Eigen::VectorXd* x, Workspace* w) const;
  /// x with x_tail at the tail DOFs and the rest what it is for those values and w's z: the
  /// solution of A x = b + d for the d, zero outside the tail, that puts the tail at x_tail.
  /// After Forward it needs the tail of Backward's x to give Backward's x; after
  /// ForwardBeforeTail, TailInverse() c.
  void BackwardGivenTail(const Eigen::VectorXd& x_tail, Eigen::VectorXd* x, Workspace* w) const;
  /// The tail block of A^-1, in the tail's order, by tail-only substitutions. Load time.
  Eigen::MatrixXd TailInverse() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hapfem
