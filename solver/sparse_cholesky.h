#pragma once
// Sparse Cholesky factor of a constant SPD matrix: CHOLMOD (SuiteSparse) orders and factors it
// in supernodal mode once; the substitutions are ours, on a copy of the supernodes, with
// Eigen's dense kernels. They allocate nothing, call no BLAS (so concurrent solves on
// different factors are safe whatever BLAS CHOLMOD was linked with) and can keep the factor in
// single precision.
//
// "Tail" DOFs can be ordered last. Then a right-hand side that is zero outside them changes
// only the tail of the forward substitution, and the tail of the solution depends only on the
// tail of the forward result. The grouped solver's interface DOFs are its tail: it needs their
// values before the bind and the full solution only once, after it (docs/SOLVER.md).

#include <memory>
#include <vector>

#include <Eigen/SparseCore>

namespace hapfem {

enum class FactorPrecision { kDouble, kSingle };

class SparseCholesky {
 public:
  /// Factors A = P^T L L^T P (A symmetric positive definite; only its lower triangle is read),
  /// with the DOFs in `tail` ordered after all others (the better of AMD and METIS on the
  /// rest, then the tail).
  /// @throws std::runtime_error if A is not positive definite or CHOLMOD fails.
  explicit SparseCholesky(const Eigen::SparseMatrix<double>& a, const std::vector<int>& tail = {},
                          FactorPrecision precision = FactorPrecision::kDouble);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  int size() const;
  /// Number of factor columns the tail operations touch (>= tail.size()).
  int tail_columns() const;
  /// Nonzeros stored in L.
  int64_t factor_nonzeros() const;

  /// What one solve writes: the forward-substitution state z and the scratch of the tail and
  /// of the supernodes, in the factor's precision. The factor itself is only read, so any
  /// number of solves may run on one factor at once, each with a workspace of its own.
  class Workspace {
   public:
    Workspace() = default;

   private:
    friend class SparseCholesky;
    Eigen::VectorXd z_d, tail_d, gather_d;
    Eigen::VectorXf z_f, tail_f, gather_f;
  };
  /// A workspace sized for this factor. Allocates: load time.
  Workspace MakeWorkspace() const;

  // All operations below are realtime-safe (no allocation) and only read the factor; they
  // write `w` (made by this factor's MakeWorkspace), which one thread at a time may use.

  /// x = A^-1 b. x must not alias b.
  void Solve(const Eigen::VectorXd& b, Eigen::VectorXd* x, Workspace* w) const;

  /// Split solve, in this order per right-hand side: Forward(b); then any number of
  /// SolveTail and AddToTail; then Backward(&x) gives x = A^-1 (b + all deltas).
  /// Forward: z = L^-1 P b, kept in w.
  void Forward(const Eigen::VectorXd& b, Workspace* w) const;
  /// The solution at the tail DOFs (in the order given at construction) for w's z.
  void SolveTail(Eigen::VectorXd* x_tail, Workspace* w) const;
  /// z += L^-1 P d, for d zero outside the tail; delta_tail holds d at the tail DOFs.
  void AddToTail(const Eigen::VectorXd& delta_tail, Workspace* w) const;
  /// x = P^T L^-T z.
  void Backward(Eigen::VectorXd* x, Workspace* w) const;

  /// The tail block of A^-1, in the tail's order, by tail-only substitutions. Load time.
  Eigen::MatrixXd TailInverse() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hapfem
