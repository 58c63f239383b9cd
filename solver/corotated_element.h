#pragma once
// Element forces and energies of linear and corotated linear elasticity.
// Reference [Mueller & Gross 2004]: M. Mueller, M. Gross, "Interactive Virtual Materials",
// Graphics Interface 2004, sec. 4 (warped stiffness).

#include "solver/tet_element.h"

namespace hapfem {

enum class Formulation {
  kLinear,     // R = I: small-strain linear FEM (not rotation invariant)
  kCorotated,  // R = polar rotation of the element's deformation gradient
};

/// The element's rotation at positions x (3 * num_nodes, m). Realtime-safe.
Mat3 ElementRotation(Formulation formulation, const TetElement& element, const Eigen::VectorXd& x);

/// Elastic displacement in the element's rest frame: u = R^T x_e - X_e up to a translation
/// (which K_e annihilates), m.
Vec12 CorotatedDisplacement(const Mat3& r, const Vec12& x_e, const Vec12& rest_e);

/// Elastic force on the element's nodes, f = -R K_e (R^T x_e - X_e), N
/// ([Mueller & Gross 2004] eq. 7), and the element's energy 1/2 u^T K_e u into *energy_j. With
/// the polar rotation f is the exact negative gradient of that energy: for an isotropic
/// material the rotation's variation does no work. Realtime-safe.
Vec12 CorotatedElementForce(const TetElement& element, const Mat3& r, const Vec12& x_e,
                            const Vec12& rest_e, double* energy_j);

/// Warped stiffness R K_e R^T (R applied to every 3x3 block), N/m. Realtime-safe.
Mat12 WarpedStiffness(const TetElement& element, const Mat3& r);

/// Consistent tangent stiffness -d f / d x_e of the corotated element force, including the
/// derivative of the polar rotation: with F = R S and G = tr(S) I - S, a variation dF rotates
/// R by dR = R [w]x, w = G^-1 axial(R^T dF - dF^T R). Not symmetric in general. Where G is
/// singular (an element inverted or flat) the rotation term is dropped, leaving the warped
/// stiffness. N/m.
Mat12 CorotatedTangentStiffness(const TetElement& element, const Mat3& r, const Vec12& x_e,
                                const Vec12& rest_e);

}  // namespace hapfem
