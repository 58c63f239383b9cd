#include "solver/energy.h"

namespace hapfem {

double KineticEnergy(const FemModel& model, const Eigen::VectorXd& v) {
  double sum = 0.0;
  for (int i = 0; i < model.num_nodes(); ++i)
    sum += model.node_mass_kg()[i] * NodeOf(v, i).squaredNorm();
  return 0.5 * sum;
}

double ElasticEnergy(const FemModel& model, Formulation formulation, const Eigen::VectorXd& x) {
  double sum = 0.0;
  for (const TetElement& e : model.elements()) {
    const Mat3 r = ElementRotation(formulation, e, x);
    const Vec12 u =
        CorotatedDisplacement(r, GatherElement(e, x), GatherElement(e, model.rest_positions_m()));
    sum += u.dot(e.stiffness * u);
  }
  return 0.5 * sum;
}

double LoadPotential(const FemModel& model, const Eigen::VectorXd& x) {
  return -model.external_force_n().dot(x - model.rest_positions_m());
}

double TotalEnergy(const FemModel& model, Formulation formulation, const BodyState& state) {
  return KineticEnergy(model, state.velocities_m_per_s) +
         ElasticEnergy(model, formulation, state.positions_m) +
         LoadPotential(model, state.positions_m);
}

}  // namespace hapfem
