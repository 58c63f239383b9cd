#include "solver/sparse_cholesky.h"

#include <cholmod.h>

#include <stdexcept>
#include <string>

namespace hapfem {

struct SparseCholesky::Impl {
  cholmod_common common;
  cholmod_factor* factor = nullptr;
  cholmod_dense* workspace = nullptr;  // E of the supernodal solves: maxesize x 1
  mutable Eigen::VectorXd permuted;    // P b, then the solution in the permuted order
  cholmod_dense view;                  // a cholmod_dense header over `permuted`
};

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& a)
    : impl_(new Impl), size_(static_cast<int>(a.rows())) {
  Impl& s = *impl_;
  cholmod_start(&s.common);
  s.common.supernodal = CHOLMOD_SUPERNODAL;
  s.common.print = 0;
  s.common.error_handler = nullptr;

  Eigen::SparseMatrix<double> lower = a.triangularView<Eigen::Lower>();
  lower.makeCompressed();
  cholmod_sparse view_a{};
  view_a.nrow = view_a.ncol = static_cast<size_t>(lower.rows());
  view_a.nzmax = static_cast<size_t>(lower.nonZeros());
  view_a.p = lower.outerIndexPtr();
  view_a.i = lower.innerIndexPtr();
  view_a.x = lower.valuePtr();
  view_a.stype = -1;  // symmetric, lower triangle stored
  view_a.itype = CHOLMOD_INT;
  view_a.xtype = CHOLMOD_REAL;
  view_a.dtype = CHOLMOD_DOUBLE;
  view_a.sorted = 1;
  view_a.packed = 1;

  s.factor = cholmod_analyze(&view_a, &s.common);
  const bool ok = s.factor && cholmod_factorize(&view_a, s.factor, &s.common) &&
                  s.common.status == CHOLMOD_OK && s.factor->is_super;
  if (!ok) {
    const int status = s.common.status;
    if (s.factor) cholmod_free_factor(&s.factor, &s.common);
    cholmod_finish(&s.common);
    delete impl_;
    throw std::runtime_error("sparse Cholesky: factorization failed (CHOLMOD status " +
                             std::to_string(status) +
                             "; the matrix must be symmetric positive definite)");
  }
  s.workspace =
      cholmod_allocate_dense(std::max<size_t>(s.factor->maxesize, 1), 1,
                             std::max<size_t>(s.factor->maxesize, 1), CHOLMOD_REAL, &s.common);
  s.permuted = Eigen::VectorXd::Zero(size_);
  s.view = cholmod_dense{};
  s.view.nrow = s.view.nzmax = s.view.d = static_cast<size_t>(size_);
  s.view.ncol = 1;
  s.view.x = s.permuted.data();
  s.view.xtype = CHOLMOD_REAL;
  s.view.dtype = CHOLMOD_DOUBLE;
}

SparseCholesky::~SparseCholesky() {
  cholmod_free_dense(&impl_->workspace, &impl_->common);
  cholmod_free_factor(&impl_->factor, &impl_->common);
  cholmod_finish(&impl_->common);
  delete impl_;
}

void SparseCholesky::Solve(const Eigen::VectorXd& b, Eigen::VectorXd* x) const {
  Impl& s = *impl_;
  const int* perm = static_cast<const int*>(s.factor->Perm);
  for (int k = 0; k < size_; ++k) s.permuted[k] = b[perm[k]];
  cholmod_super_lsolve(s.factor, &s.view, s.workspace, &s.common);
  cholmod_super_ltsolve(s.factor, &s.view, s.workspace, &s.common);
  for (int k = 0; k < size_; ++k) (*x)[perm[k]] = s.permuted[k];
}

}  // namespace hapfem
