#pragma once
// Small dense systems on a realtime path, in place in the leading n x n block of a
// preallocated matrix (Eigen's decompositions would allocate when the size changes): Cholesky
// for the contact's SPD Delassus operators, LU with partial pivoting for its stiffness.

#include <Eigen/Core>

namespace hapfem {

/// L L^T of the leading n x n block of *a, L in its lower triangle. False when the block is
/// not positive definite.
bool CholeskyInPlace(Eigen::MatrixXd* a, int n);

/// b = (L L^T)^-1 b for the n entries of b, with L from CholeskyInPlace.
void CholeskySolveInPlace(const Eigen::MatrixXd& l, int n, double* b);

/// P A = L U of the leading n x n block of *a in place (unit L below the diagonal), the row
/// exchanges in pivots[0..n). False when a pivot is zero (singular to working precision).
bool LuInPlace(Eigen::MatrixXd* a, int n, int* pivots);

/// The leading n rows of the columns of *b = A^-1 b, with the factors from LuInPlace.
void LuSolveInPlace(const Eigen::MatrixXd& lu, int n, const int* pivots, Eigen::MatrixXd* b);

}  // namespace hapfem
