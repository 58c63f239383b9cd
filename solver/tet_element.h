#pragma once
// Linear (constant-strain) tetrahedron: strain-displacement matrix, stiffness, lumped mass.
// Reference: Zienkiewicz & Taylor, The Finite Element Method, vol. 1, ch. 6 (linear tets).

#include "solver/material.h"
#include "solver/types.h"

namespace hapfem {

/// Rest data of one tet. Element DOFs are ordered node-major: (u0x, u0y, u0z, u1x, ...).
struct TetElement {
  Tet nodes;
  double volume_m3;
  Mat3 rest_edges_inv;         // D_m^-1, with D_m = [X1-X0, X2-X0, X3-X0], 1/m
  std::array<Vec3, 4> grad_n;  // gradients of the shape functions N_a, 1/m (sum to zero)
  Mat12 stiffness;             // K_e = V B^T D B, N/m
};

using StrainDisplacement = Eigen::Matrix<double, 6, 12>;
using Elasticity = Eigen::Matrix<double, 6, 6>;

/// Builds the rest data of a tet from its rest positions (m), which must be positively oriented.
TetElement BuildTetElement(const Tet& nodes, const std::array<Vec3, 4>& rest_positions_m,
                           const LameParameters& lame);

/// B: Voigt strain (exx, eyy, ezz, 2exy, 2eyz, 2exz) = B u_e, 1/m.
StrainDisplacement BuildStrainDisplacement(const std::array<Vec3, 4>& grad_n);

/// D: Voigt stress = D strain for an isotropic material, Pa.
Elasticity BuildIsotropicElasticity(const LameParameters& lame);

/// Lumped mass of each of the element's four nodes: rho V / 4, kg.
double LumpedNodeMass(const TetElement& element, double density_kg_per_m3);

/// Deformation gradient F = D_s D_m^-1 of the element at positions x (3 * num_nodes, m).
Mat3 DeformationGradient(const TetElement& element, const Eigen::VectorXd& x);

/// Gathers the element's 12 DOFs from a (3 * num_nodes) vector.
Vec12 GatherElement(const TetElement& element, const Eigen::VectorXd& v);

}  // namespace hapfem
