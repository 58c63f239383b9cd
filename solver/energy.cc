#include "solver/energy.h"

namespace hapfem {

double KineticEnergy(const FemModel& model, const Eigen::VectorXd& v) {
  double sum = 0.0;
  for (int i = 0; i < model.num_nodes(); ++i)
    sum += model.node_mass_kg()[i] * NodeOf(v, i).squaredNorm();
  return 0.5 * sum;
}

double ElasticEnergy(const FemModel& model, Formulation formulation, const Eigen::VectorXd& x) {
  // The element energy as the force computes it (one rule for both, CorotatedElementForce).
  double sum = 0.0;
  for (const TetElement& e : model.elements()) {
    double energy_j = 0.0;
    CorotatedElementForce(e, ElementRotation(formulation, e, x), GatherElement(e, x),
                          GatherElement(e, model.rest_positions_m()), &energy_j);
    sum += energy_j;
  }
  return sum;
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
