#include "solver/reference_solver.h"

#include <cmath>
#include <string>

#include "solver/energy.h"
#include "solver/validation.h"

namespace hapfem {

void ValidateReferenceSolverSettings(const ReferenceSolverSettings& s) {
  RequireValue(s.timestep_s > 0, "time.timestep_s", s.timestep_s, "> 0");
  RequireValue(s.pcg.relative_tolerance > 0 && s.pcg.relative_tolerance < 1,
               "reference_solver.pcg_relative_tolerance", s.pcg.relative_tolerance, "in (0, 1)");
  RequireValue(s.pcg.max_iterations >= 1, "reference_solver.pcg_max_iterations",
               s.pcg.max_iterations, ">= 1");
  RequireValue(s.static_relative_tolerance > 0 && s.static_relative_tolerance < 1,
               "reference_solver.static_relative_tolerance", s.static_relative_tolerance,
               "in (0, 1)");
  RequireValue(s.static_max_iterations >= 1, "reference_solver.static_max_iterations",
               s.static_max_iterations, ">= 1");
}

ReferenceSolver::ReferenceSolver(const FemModel* model, const ReferenceSolverSettings& settings)
    : model_(model),
      settings_(settings),
      system_(model->mesh()),
      pcg_(model->num_nodes()),
      rotations_(model->elements().size(), Mat3::Identity()),
      force_(model->num_dofs()),
      rhs_(model->num_dofs()),
      next_velocity_(model->num_dofs()),
      next_position_(model->num_dofs()),
      step_(model->num_dofs()) {
  ValidateReferenceSolverSettings(settings);
}

void ReferenceSolver::UpdateRotations(const Eigen::VectorXd& x) {
  const auto& elements = model_->elements();
  for (size_t e = 0; e < elements.size(); ++e) {
    rotations_[e] = ElementRotation(settings_.formulation, elements[e], x);
  }
}

double ReferenceSolver::ComputeElasticForces(const Eigen::VectorXd& x,
                                             Eigen::VectorXd* force_n) noexcept {
  UpdateRotations(x);
  force_n->setZero();
  double energy_j = 0.0;
  const auto& elements = model_->elements();
  for (size_t e = 0; e < elements.size(); ++e) {
    const TetElement& el = elements[e];
    double element_energy_j = 0.0;
    const Vec12 f =
        CorotatedElementForce(el, rotations_[e], GatherElement(el, x),
                              GatherElement(el, model_->rest_positions_m()), &element_energy_j);
    energy_j += element_energy_j;
    for (int a = 0; a < 4; ++a) NodeOf(*force_n, el.nodes[a]) += f.segment<3>(3 * a);
  }
  return energy_j;
}

double ReferenceSolver::ComputeResidualForce(const Eigen::VectorXd& x, Eigen::VectorXd* force_n) {
  const double elastic_energy_j = ComputeElasticForces(x, force_n);
  *force_n += model_->external_force_n();
  for (int i = 0; i < model_->num_nodes(); ++i)
    if (model_->is_fixed()[i]) NodeOf(*force_n, i).setZero();
  return elastic_energy_j + LoadPotential(*model_, x);
}

void ReferenceSolver::AssembleSystem(double mass_coefficient, double stiffness_coefficient) {
  system_.SetZero();
  const auto& elements = model_->elements();
  for (size_t e = 0; e < elements.size(); ++e) {
    system_.AddElementMatrix(static_cast<int>(e),
                             stiffness_coefficient * WarpedStiffness(elements[e], rotations_[e]));
  }
  if (mass_coefficient != 0.0) {
    for (int i = 0; i < model_->num_nodes(); ++i)
      system_.AddToDiagonal(i, mass_coefficient * model_->node_mass_kg()[i]);
  }
}

void ReferenceSolver::AssembleTangent(const Eigen::VectorXd& x) {
  if (settings_.formulation == Formulation::kLinear) return AssembleSystem(0.0, 1.0);
  system_.SetZero();
  const auto& elements = model_->elements();
  for (size_t e = 0; e < elements.size(); ++e) {
    const TetElement& el = elements[e];
    system_.AddElementMatrix(
        static_cast<int>(e),
        CorotatedTangentStiffness(el, rotations_[e], GatherElement(el, x),
                                  GatherElement(el, model_->rest_positions_m())));
  }
}

double ReferenceSolver::FreeNorm(const Eigen::VectorXd& v) const {
  double sum = 0.0;
  for (int i = 0; i < model_->num_nodes(); ++i)
    if (!model_->is_fixed()[i]) sum += NodeOf(v, i).squaredNorm();
  return std::sqrt(sum);
}

StepReport ReferenceSolver::Step(BodyState* state) noexcept {
  const double dt = settings_.timestep_s;
  const RayleighDamping& damping = model_->damping();
  const Eigen::VectorXd& x = state->positions_m;
  const Eigen::VectorXd& v = state->velocities_m_per_s;

  // Right-hand side M v^i + dt (f_ext + f_el(x^i)), with the rotations of x^i.
  ComputeResidualForce(x, &force_);
  for (int i = 0; i < model_->num_nodes(); ++i)
    NodeOf(rhs_, i) = model_->node_mass_kg()[i] * NodeOf(v, i) + dt * NodeOf(force_, i);

  // (M + dt alpha M + dt beta K' + dt^2 K') v^{i+1} = rhs, warm-started from v^i.
  AssembleSystem(1.0 + dt * damping.alpha_per_s, dt * damping.beta_s + dt * dt);
  next_velocity_ = v;
  StepReport report;
  report.pcg = pcg_.Solve(system_, rhs_, model_->is_fixed(), settings_.pcg, &next_velocity_);
  next_position_ = x + dt * next_velocity_;

  if (!next_position_.allFinite() || !next_velocity_.allFinite()) {
    report.outcome = StepOutcome::kNonFinite;
    return report;
  }
  state->velocities_m_per_s = next_velocity_;
  state->positions_m = next_position_;
  report.outcome = report.pcg.converged ? StepOutcome::kOk : StepOutcome::kNotConverged;
  return report;
}

}  // namespace hapfem
