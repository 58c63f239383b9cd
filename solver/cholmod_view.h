#pragma once
// CHOLMOD's view of the lower triangle of an Eigen sparse matrix, without a copy. For code
// that calls CHOLMOD directly (sparse_cholesky.cc, the kernel benchmarks).

#include <cholmod.h>

#include <Eigen/SparseCore>

namespace hapfem {

/// @param lower compressed, column-major, lower triangle only; must outlive the view.
inline cholmod_sparse ViewLower(Eigen::SparseMatrix<double>& lower) {
  cholmod_sparse view{};
  view.nrow = view.ncol = static_cast<size_t>(lower.rows());
  view.nzmax = static_cast<size_t>(lower.nonZeros());
  view.p = lower.outerIndexPtr();
  view.i = lower.innerIndexPtr();
  view.x = lower.valuePtr();
  view.stype = -1;  // symmetric, lower triangle stored
  view.itype = CHOLMOD_INT;
  view.xtype = CHOLMOD_REAL;
  view.dtype = CHOLMOD_DOUBLE;
  view.sorted = 1;
  view.packed = 1;
  return view;
}

}  // namespace hapfem
