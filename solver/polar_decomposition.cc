#include "solver/polar_decomposition.h"

#include <Eigen/LU>
#include <Eigen/SVD>

namespace hapfem {

Mat3 PolarRotation(const Mat3& f) {
  const Eigen::JacobiSVD<Mat3> svd(f, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 u = svd.matrixU();
  const Mat3& v = svd.matrixV();
  // Singular values are sorted in decreasing order: the last column is the least stretch.
  if ((u * v.transpose()).determinant() < 0) u.col(2) = -u.col(2);
  return u * v.transpose();
}

}  // namespace hapfem
