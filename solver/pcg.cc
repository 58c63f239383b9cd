#include "solver/pcg.h"

#include <Eigen/LU>
#include <cmath>

namespace hapfem {

PcgSolver::PcgSolver(int num_nodes)
    : inverse_diagonal_(num_nodes, Mat3::Zero()),
      r_(3 * num_nodes),
      z_(3 * num_nodes),
      p_(3 * num_nodes),
      q_(3 * num_nodes) {}

void PcgSolver::ApplyPreconditioner(const Eigen::VectorXd& r, Eigen::VectorXd* z) const {
  for (int i = 0; i < static_cast<int>(inverse_diagonal_.size()); ++i) {
    NodeOf(*z, i).noalias() = inverse_diagonal_[i] * NodeOf(r, i);
  }
}

PcgResult PcgSolver::Solve(const BlockSparseMatrix3& a, const Eigen::VectorXd& b,
                           const std::vector<uint8_t>& is_fixed, const PcgSettings& settings,
                           Eigen::VectorXd* x) {
  const int n = a.num_block_rows();
  for (int i = 0; i < n; ++i) {
    inverse_diagonal_[i] = is_fixed[i] ? Mat3::Zero() : Mat3(a.diagonal_block(i).inverse());
    if (is_fixed[i]) NodeOf(*x, i).setZero();
  }

  PcgResult result;
  double b_norm_sq = 0.0;
  for (int i = 0; i < n; ++i)
    if (!is_fixed[i]) b_norm_sq += NodeOf(b, i).squaredNorm();
  if (b_norm_sq == 0.0) {
    x->setZero();
    result.converged = true;
    return result;
  }

  // r = b - A x on the free DOFs, zero on the fixed ones.
  a.Multiply(*x, &q_);
  r_.noalias() = b - q_;
  for (int i = 0; i < n; ++i)
    if (is_fixed[i]) NodeOf(r_, i).setZero();
  ApplyPreconditioner(r_, &z_);
  p_ = z_;
  double rz = r_.dot(z_);
  const double tol_sq = settings.relative_tolerance * settings.relative_tolerance * b_norm_sq;
  double r_norm_sq = r_.squaredNorm();

  while (r_norm_sq > tol_sq && result.iterations < settings.max_iterations) {
    a.Multiply(p_, &q_);
    for (int i = 0; i < n; ++i)
      if (is_fixed[i]) NodeOf(q_, i).setZero();
    const double pq = p_.dot(q_);
    if (!(pq > 0)) break;  // not SPD on the free DOFs (or NaN): stop, reported unconverged
    const double alpha = rz / pq;
    x->noalias() += alpha * p_;
    r_.noalias() -= alpha * q_;
    ApplyPreconditioner(r_, &z_);
    const double rz_next = r_.dot(z_);
    p_ = z_ + (rz_next / rz) * p_;
    rz = rz_next;
    r_norm_sq = r_.squaredNorm();
    ++result.iterations;
  }
  result.relative_residual = std::sqrt(r_norm_sq / b_norm_sq);
  result.converged = r_norm_sq <= tol_sq;
  return result;
}

}  // namespace hapfem
