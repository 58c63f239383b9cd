#include "solver/corotated_element.h"

#include <cmath>

#include "solver/polar_decomposition.h"

namespace hapfem {

Mat3 ElementRotation(Formulation formulation, const TetElement& element, const Eigen::VectorXd& x) {
  if (formulation == Formulation::kLinear) return Mat3::Identity();
  return PolarRotation(DeformationGradient(element, x));
}

Vec12 CorotatedDisplacement(const Mat3& r, const Vec12& x_e, const Vec12& rest_e) {
  // Relative to node 0: K_e annihilates translations, so this changes nothing in exact
  // arithmetic, but it keeps a body far from the origin free of round-off in the translation.
  Vec12 u;
  for (int a = 0; a < 4; ++a) {
    u.segment<3>(3 * a).noalias() = r.transpose() * (x_e.segment<3>(3 * a) - x_e.segment<3>(0)) -
                                    (rest_e.segment<3>(3 * a) - rest_e.segment<3>(0));
  }
  return u;
}

Vec12 CorotatedElementForce(const TetElement& element, const Mat3& r, const Vec12& x_e,
                            const Vec12& rest_e, double* energy_j) {
  const Vec12 u = CorotatedDisplacement(r, x_e, rest_e);
  Vec12 local_force;
  local_force.noalias() = -(element.stiffness * u);
  *energy_j = -0.5 * u.dot(local_force);
  Vec12 f;
  for (int a = 0; a < 4; ++a) f.segment<3>(3 * a).noalias() = r * local_force.segment<3>(3 * a);
  return f;
}

Mat12 WarpedStiffness(const TetElement& element, const Mat3& r) {
  Mat12 k;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      k.block<3, 3>(3 * a, 3 * b).noalias() =
          r * element.stiffness.block<3, 3>(3 * a, 3 * b) * r.transpose();
  return k;
}

Mat12 CorotatedTangentStiffness(const TetElement& element, const Mat3& r, const Vec12& x_e,
                                const Vec12& rest_e) {
  Mat12 tangent = WarpedStiffness(element, r);
  Mat3 f;
  f.setZero();
  for (int a = 0; a < 4; ++a) f += x_e.segment<3>(3 * a) * element.grad_n[a].transpose();
  const Mat3 s = r.transpose() * f;
  const Mat3 g = s.trace() * Mat3::Identity() - s;
  // G's smallest eigenvalue is the sum of the two smallest singular values of F.
  if (!(std::abs(g.determinant()) > 1e-12 * std::pow(std::abs(s.trace()) + 1e-300, 3))) {
    return tangent;
  }
  const Mat3 g_inv = g.inverse();
  const Vec12 ku = element.stiffness * CorotatedDisplacement(r, x_e, rest_e);
  for (int a = 0; a < 4; ++a) {
    for (int k = 0; k < 3; ++k) {
      // dF = e_k grad_a^T, so R^T dF - dF^T R = r_k g^T - g r_k^T with r_k = R^T e_k, whose
      // axial vector is g x r_k.
      const Vec3 w = g_inv * element.grad_n[a].cross(r.row(k).transpose());
      Mat3 w_cross;
      w_cross << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
      const Mat3 dr = r * w_cross;
      // d f = -dR K u - R K (dR^T (x_b - x_0)); the R K R^T dx part is the warped stiffness.
      Vec12 du;
      for (int b = 0; b < 4; ++b) {
        du.segment<3>(3 * b).noalias() =
            dr.transpose() * (x_e.segment<3>(3 * b) - x_e.segment<3>(0));
      }
      const Vec12 k_du = element.stiffness * du;
      Vec12 column;
      for (int b = 0; b < 4; ++b) {
        column.segment<3>(3 * b).noalias() = dr * ku.segment<3>(3 * b) + r * k_du.segment<3>(3 * b);
      }
      tangent.col(3 * a + k) += column;
    }
  }
  return tangent;
}

}  // namespace hapfem
