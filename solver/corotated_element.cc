#include "solver/corotated_element.h"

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
    u.segment<3>(3 * a).noalias() =
        r.transpose() * (x_e.segment<3>(3 * a) - x_e.segment<3>(0)) -
        (rest_e.segment<3>(3 * a) - rest_e.segment<3>(0));
  }
  return u;
}

Vec12 CorotatedElementForce(const TetElement& element, const Mat3& r, const Vec12& x_e,
                            const Vec12& rest_e) {
  const Vec12 u = CorotatedDisplacement(r, x_e, rest_e);
  Vec12 local_force;
  local_force.noalias() = -(element.stiffness * u);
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

}  // namespace hapfem
