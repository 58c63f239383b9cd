#pragma once
// Energies of a body state, J. Realtime-safe (no allocation).

#include "solver/body_state.h"
#include "solver/corotated_element.h"
#include "solver/fem_model.h"

namespace hapfem {

/// 1/2 sum_i m_i |v_i|^2.
double KineticEnergy(const FemModel& model, const Eigen::VectorXd& velocities_m_per_s);

/// sum_e 1/2 u_e^T K_e u_e with u_e = R_e^T x_e - X_e (R_e = I for the linear formulation).
double ElasticEnergy(const FemModel& model, Formulation formulation,
                     const Eigen::VectorXd& positions_m);

/// Potential of the constant external loads, -f_ext . (x - X) (zero at rest).
double LoadPotential(const FemModel& model, const Eigen::VectorXd& positions_m);

/// Kinetic + elastic + load potential.
double TotalEnergy(const FemModel& model, Formulation formulation, const BodyState& state);

}  // namespace hapfem
