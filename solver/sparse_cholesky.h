#pragma once
// Sparse Cholesky factor of a constant SPD matrix, by CHOLMOD (SuiteSparse) in supernodal mode,
// with a solve that allocates nothing: the permutation is applied here, and the supernodal
// forward and backward substitutions run on preallocated dense workspace.

#include <Eigen/SparseCore>

namespace hapfem {

class SparseCholesky {
 public:
  /// Factors A = P^T L L^T P (A symmetric positive definite; only its lower triangle is read).
  /// @throws std::runtime_error if A is not positive definite or CHOLMOD fails.
  explicit SparseCholesky(const Eigen::SparseMatrix<double>& a);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  int size() const { return size_; }

  /// x = A^-1 b. Realtime-safe; thread-safe across instances, not on one instance (it uses
  /// the instance's workspace). x must not alias b.
  void Solve(const Eigen::VectorXd& b, Eigen::VectorXd* x) const;

 private:
  struct Impl;
  Impl* impl_;
  int size_;
};

}  // namespace hapfem
