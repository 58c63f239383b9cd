#pragma once
// Preconditioned conjugate gradients on a BlockSparseMatrix3 with fixed (Dirichlet) nodes
// filtered out, block-Jacobi preconditioned. Work vectors are allocated once, at construction.

#include <vector>

#include <Eigen/Core>

#include "solver/block_sparse_matrix.h"

namespace hapfem {

struct PcgSettings {
  double relative_tolerance = 1e-8;  // stop when |r| <= tol |b| on the free DOFs
  int max_iterations = 1000;         // >= 1
};

struct PcgResult {
  int iterations = 0;
  double relative_residual = 0.0;  // |b - A x| / |b| on the free DOFs
  bool converged = false;
};

class PcgSolver {
 public:
  /// @param num_nodes block size of the systems this instance solves.
  explicit PcgSolver(int num_nodes);

  /// Solves A x = b for the free nodes (is_fixed[i] == 0); fixed nodes' entries of x are set
  /// to zero. x holds the initial guess on entry. A must be symmetric positive definite on the
  /// free DOFs. Realtime-safe: allocates nothing.
  PcgResult Solve(const BlockSparseMatrix3& a, const Eigen::VectorXd& b,
                  const std::vector<uint8_t>& is_fixed, const PcgSettings& settings,
                  Eigen::VectorXd* x);

 private:
  void ApplyPreconditioner(const Eigen::VectorXd& r, Eigen::VectorXd* z) const;

  std::vector<Mat3> inverse_diagonal_;  // zero for fixed nodes: filters them everywhere
  Eigen::VectorXd r_, z_, p_, q_;
};

}  // namespace hapfem
