#include "solver/tet_element.h"

#include <Eigen/LU>

namespace hapfem {

StrainDisplacement BuildStrainDisplacement(const std::array<Vec3, 4>& grad_n) {
  StrainDisplacement b = StrainDisplacement::Zero();
  for (int a = 0; a < 4; ++a) {
    const Vec3& g = grad_n[a];
    const int c = 3 * a;
    b(0, c + 0) = g.x();
    b(1, c + 1) = g.y();
    b(2, c + 2) = g.z();
    b(3, c + 0) = g.y();  // 2 exy
    b(3, c + 1) = g.x();
    b(4, c + 1) = g.z();  // 2 eyz
    b(4, c + 2) = g.y();
    b(5, c + 0) = g.z();  // 2 exz
    b(5, c + 2) = g.x();
  }
  return b;
}

Elasticity BuildIsotropicElasticity(const LameParameters& lame) {
  Elasticity d = Elasticity::Zero();
  d.topLeftCorner<3, 3>().setConstant(lame.lambda_pa);
  d.topLeftCorner<3, 3>().diagonal().array() += 2.0 * lame.mu_pa;
  d.bottomRightCorner<3, 3>().diagonal().setConstant(lame.mu_pa);
  return d;
}

TetElement BuildTetElement(const Tet& nodes, const std::array<Vec3, 4>& x,
                           const LameParameters& lame) {
  TetElement e;
  e.nodes = nodes;
  Mat3 rest_edges;
  rest_edges << x[1] - x[0], x[2] - x[0], x[3] - x[0];
  e.volume_m3 = rest_edges.determinant() / 6.0;
  e.rest_edges_inv = rest_edges.inverse();
  // Rows of D_m^-1 are the gradients of N_1..N_3; N_0 = 1 - N_1 - N_2 - N_3.
  for (int a = 1; a < 4; ++a) e.grad_n[a] = e.rest_edges_inv.row(a - 1).transpose();
  e.grad_n[0] = -(e.grad_n[1] + e.grad_n[2] + e.grad_n[3]);
  const StrainDisplacement b = BuildStrainDisplacement(e.grad_n);
  e.stiffness.noalias() = e.volume_m3 * b.transpose() * BuildIsotropicElasticity(lame) * b;
  // Symmetrise away the round-off of the triple product.
  const Mat12 k = 0.5 * (e.stiffness + e.stiffness.transpose());
  e.stiffness = k;
  return e;
}

double LumpedNodeMass(const TetElement& element, double density_kg_per_m3) {
  return density_kg_per_m3 * element.volume_m3 / 4.0;
}

Mat3 DeformationGradient(const TetElement& element, const Eigen::VectorXd& x) {
  const Vec3 x0 = NodeOf(x, element.nodes[0]);
  Mat3 deformed_edges;
  deformed_edges << NodeOf(x, element.nodes[1]) - x0, NodeOf(x, element.nodes[2]) - x0,
      NodeOf(x, element.nodes[3]) - x0;
  return deformed_edges * element.rest_edges_inv;
}

Vec12 GatherElement(const TetElement& element, const Eigen::VectorXd& v) {
  Vec12 out;
  for (int a = 0; a < 4; ++a) out.segment<3>(3 * a) = NodeOf(v, element.nodes[a]);
  return out;
}

}  // namespace hapfem
