// The reference solver's static mode: the equilibrium f_ext + f_el(x) = 0 (docs/SOLVER.md,
// "Static mode").
//
// Equilibrium is the minimum of the potential energy Pi(x) = E_el(x) - f_ext . (x - X), and the
// corotated force is its exact negative gradient (CorotatedElementForce). Newton with the
// consistent tangent (rotation derivative included), each iteration a sparse LU: K_T is only
// symmetric in exact arithmetic, and static problems are ill-conditioned, where an iterative
// solver's true residual stalls at about machine epsilon times the condition number. The step is
// cut back until Pi decreases enough (Armijo), not until the residual's norm does: on a slender
// beam the residual after the full Newton step from rest is larger than at rest however good the
// step's direction, and halving until it shrank took 1/128 of the step and then crept (100
// iterations, relative residual 3.3 on the 1 m beam at q L^3 / (E I) = 2). With the energy every
// beam of docs/ACCURACY.md "Static mode" converges from rest under the full load, also started
// squeezed to half its length or mirrored through the clamp; load stepping, tried, was never
// needed, so there is none.

#include <algorithm>
#include <cmath>

#include "solver/reference_solver.h"

namespace hapfem {
namespace {

// Backtracking halvings of one Newton step before the solve is given up.
constexpr int kMaxBacktracks = 30;
// Armijo's sufficient decrease: Pi(x + a d) <= Pi(x) + kArmijo a Pi'(x; d).
constexpr double kArmijo = 1e-4;
// Near equilibrium Pi changes less than its round-off: a step whose energy change is within this
// fraction of the energy is judged by the residual instead.
constexpr double kEnergyRoundOff = 1e-11;

}  // namespace

bool ReferenceSolver::SolveAssembled(bool first_factorisation) {
  const std::vector<uint8_t>& fixed = model_->is_fixed();
  const Eigen::SparseMatrix<double> matrix = system_.ToSparse(fixed);
  if (first_factorisation) static_lu_.analyzePattern(matrix);
  static_lu_.factorize(matrix);
  if (static_lu_.info() != Eigen::Success) return false;
  Eigen::VectorXd free_rhs(matrix.rows());
  for (int i = 0, k = 0; i < model_->num_nodes(); ++i)
    if (!fixed[i]) free_rhs.segment<3>(3 * k++) = NodeOf(force_, i);
  const Eigen::VectorXd free_step = static_lu_.solve(free_rhs);
  for (int i = 0, k = 0; i < model_->num_nodes(); ++i)
    NodeOf(step_, i) = fixed[i] ? Vec3::Zero() : Vec3(free_step.segment<3>(3 * k++));
  return step_.allFinite();
}

StaticReport ReferenceSolver::SolveStatic(BodyState* state) noexcept {
  StaticReport report;
  if (!model_->has_fixed_nodes()) return report;  // K' is singular without supports

  Eigen::VectorXd& x = state->positions_m;
  for (int i = 0; i < model_->num_nodes(); ++i)
    if (model_->is_fixed()[i]) NodeOf(x, i) = NodeOf(model_->rest_positions_m(), i);
  state->velocities_m_per_s.setZero();

  double energy_j = ComputeResidualForce(x, &force_);
  double residual_n = FreeNorm(force_);
  const double scale_n = std::max(FreeNorm(model_->external_force_n()), residual_n);
  if (scale_n == 0.0) {
    report.converged = true;
    return report;
  }
  const double tolerance_n = settings_.static_relative_tolerance * scale_n;
  while (report.iterations < settings_.static_max_iterations) {
    if (residual_n <= tolerance_n) {
      report.converged = true;
      break;
    }
    ++report.iterations;
    AssembleTangent(x);  // the rotations are those of x
    // Newton's step d; Pi'(x; d) = -force . d must be negative for a descent direction.
    if (!SolveAssembled(report.iterations == 1) || !(force_.dot(step_) > 0)) break;
    const double slope_j = -force_.dot(step_);
    double step_scale = 1.0;
    bool accepted = false;
    for (int k = 0; k <= kMaxBacktracks && !accepted; ++k, step_scale *= 0.5) {
      next_position_ = x + step_scale * step_;
      const double next_energy_j = ComputeResidualForce(next_position_, &force_);
      const double next_residual_n = FreeNorm(force_);
      const bool sufficient_decrease = next_energy_j <= energy_j + kArmijo * step_scale * slope_j;
      const bool flat_but_closer =
          std::abs(next_energy_j - energy_j) <= kEnergyRoundOff * std::abs(energy_j) &&
          next_residual_n < residual_n;
      accepted = std::isfinite(next_energy_j) && (sufficient_decrease || flat_but_closer);
      if (accepted) {
        energy_j = next_energy_j;
        residual_n = next_residual_n;
      }
    }
    if (!accepted) break;
    x = next_position_;  // force_ and the rotations are those of the accepted step
  }
  report.relative_residual = residual_n / scale_n;
  return report;
}

}  // namespace hapfem
