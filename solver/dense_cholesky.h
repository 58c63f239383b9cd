#pragma once
// In-place Cholesky of the leading n x n block of a preallocated dense matrix, and the solve
// with it: small SPD systems on a realtime path (the contact's Delassus operators), where
// Eigen's LLT would allocate when the size changes.

#include <Eigen/Core>

namespace hapfem {

/// L L^T of the leading n x n block of *a, L in its lower triangle. False when the block is
/// not positive definite.
bool CholeskyInPlace(Eigen::MatrixXd* a, int n);

/// b = (L L^T)^-1 b for the n entries of b, with L from CholeskyInPlace.
void CholeskySolveInPlace(const Eigen::MatrixXd& l, int n, double* b);

}  // namespace hapfem
