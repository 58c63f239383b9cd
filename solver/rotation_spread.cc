#include "solver/rotation_spread.h"

#include <algorithm>
#include <cmath>

#include "solver/polar_decomposition.h"

namespace hapfem {

double RotationAngle(const Mat3& a, const Mat3& b) {
  // From both the sine (the skew part's axial vector) and the cosine (the trace): acos of the
  // trace alone loses half the digits near 0 (1e-8 rad for a rigid turn).
  const Mat3 m = a.transpose() * b;
  const double sine = 0.5 * Vec3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)).norm();
  const double cosine = 0.5 * (m.trace() - 1.0);
  return std::atan2(sine, cosine);
}

std::vector<Mat3> FittedGroupRotations(const FemModel& model, const std::vector<int>& group_of_tet,
                                       int groups, RotationFit fit, const Eigen::VectorXd& x) {
  const auto& elements = model.elements();
  std::vector<Mat3> a(groups, Mat3::Zero());
  if (fit == RotationFit::kDeformationGradient) {
    // A = sum_e V_e F_e over the group's tets.
    for (size_t e = 0; e < elements.size(); ++e)
      a[group_of_tet[e]] += elements[e].volume_m3 * DeformationGradient(elements[e], x);
  } else {
    // A_pq = sum_i m_i (x_i - x_cm)(X_i - X_cm)^T over the copies, each tet giving rho V / 4 to
    // each of its nodes' copies (GroupSystem's lumped masses).
    const Eigen::VectorXd& rest = model.rest_positions_m();
    std::vector<double> mass(groups, 0.0);
    std::vector<Vec3> centre(groups, Vec3::Zero()), rest_centre(groups, Vec3::Zero());
    for (size_t e = 0; e < elements.size(); ++e) {
      const int g = group_of_tet[e];
      const double m = model.element_node_mass_kg(static_cast<int>(e));
      for (int node : elements[e].nodes) {
        mass[g] += m;
        centre[g] += m * NodeOf(x, node);
        rest_centre[g] += m * NodeOf(rest, node);
      }
    }
    for (int g = 0; g < groups; ++g) {
      centre[g] /= mass[g];
      rest_centre[g] /= mass[g];
    }
    for (size_t e = 0; e < elements.size(); ++e) {
      const int g = group_of_tet[e];
      const double m = model.element_node_mass_kg(static_cast<int>(e));
      for (int node : elements[e].nodes) {
        a[g].noalias() +=
            m * (NodeOf(x, node) - centre[g]) * (NodeOf(rest, node) - rest_centre[g]).transpose();
      }
    }
  }
  std::vector<Mat3> rotations(groups);
  for (int g = 0; g < groups; ++g) rotations[g] = PolarRotation(a[g]);
  return rotations;
}

double ElementRotationSpread(const TetElement& element, const Mat3& group_rotation,
                             const Eigen::VectorXd& x) {
  return RotationAngle(group_rotation, PolarRotation(DeformationGradient(element, x)));
}

double MaxRotationSpread(const FemModel& model, const std::vector<int>& group_of_tet,
                         const std::vector<Mat3>& group_rotations, const Eigen::VectorXd& x) {
  double worst = 0.0;
  const auto& elements = model.elements();
  for (size_t e = 0; e < elements.size(); ++e) {
    worst =
        std::max(worst, ElementRotationSpread(elements[e], group_rotations[group_of_tet[e]], x));
  }
  return worst;
}

void RotationSpreadPasses::Record(double angle_rad) {
  pass_max_rad_ = std::max(pass_max_rad_, angle_rad);
  if (++cursor_ < num_tets_) return;
  last_pass_max_rad_ = pass_max_rad_;
  pass_max_rad_ = 0.0;
  cursor_ = 0;
}

void RotationSpreadPasses::Reset() {
  cursor_ = 0;
  pass_max_rad_ = 0.0;
  last_pass_max_rad_ = 0.0;
}

}  // namespace hapfem
