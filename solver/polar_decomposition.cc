#include "solver/polar_decomposition.h"

#include <cmath>

#include <Eigen/Geometry>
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

int ExtractRotation(const Mat3& a, int max_iterations, Eigen::Quaterniond* q) {
  // Stop when the rotation update is below this angle, rad (a few ulps of an O(1) angle).
  constexpr double kConverged = 1e-12;
  for (int i = 0; i < max_iterations; ++i) {
    const Mat3 r = q->toRotationMatrix();
    const Vec3 torque =
        r.col(0).cross(a.col(0)) + r.col(1).cross(a.col(1)) + r.col(2).cross(a.col(2));
    const double alignment =
        std::abs(r.col(0).dot(a.col(0)) + r.col(1).dot(a.col(1)) + r.col(2).dot(a.col(2)));
    const Vec3 omega = torque / (alignment + 1e-300);
    const double angle = omega.norm();
    if (!(angle > kConverged)) return i;  // also stops on NaN input, keeping q
    *q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle)) * *q;
    q->normalize();
  }
  return max_iterations;
}

}  // namespace hapfem
