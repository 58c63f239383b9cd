#pragma once
// The reference solver: ordinary corotated linear FEM with one rotation per element
// ([Mueller & Gross 2004], see corotated_element.h), implicit Euler, solved every step by
// block-Jacobi preconditioned conjugate gradients; plus a static mode that finds the equilibrium
// (reference_solver_static.cc: Newton with the consistent tangent and a line search on the
// energy). It is the accuracy reference and the speed baseline for the grouped
// solver.
//
// Implicit Euler in velocity form, with the elastic force linearised about x^i through the
// warped stiffness K' = sum_e R_e K_e R_e^T and Rayleigh damping C = alpha M + beta K':
//   (M + dt C + dt^2 K') v^{i+1} = M v^i + dt (f_ext + f_el(x^i)),   x^{i+1} = x^i + dt v^{i+1}.
// Fixed nodes keep v = 0 and x = X.

#include <vector>

#include <Eigen/SparseLU>

#include "solver/block_sparse_matrix.h"
#include "solver/body_state.h"
#include "solver/corotated_element.h"
#include "solver/fem_model.h"
#include "solver/pcg.h"

namespace hapfem {

struct ReferenceSolverSettings {
  Formulation formulation = Formulation::kCorotated;
  double timestep_s = 1e-3;                 // s, > 0
  PcgSettings pcg;                          // per dynamic step
  double static_relative_tolerance = 1e-6;  // |residual force| / |external force|
  int static_max_iterations = 100;          // Newton iterations, >= 1
};

/// @throws ValidationError naming the setting (keys as in the scene config).
void ValidateReferenceSolverSettings(const ReferenceSolverSettings& settings);

enum class StepOutcome {
  kOk,
  kNotConverged,  // PCG hit its iteration cap; the (inexact) step was applied
  kNonFinite,     // the step produced NaN/Inf; the state was left unchanged
};

struct StepReport {
  StepOutcome outcome = StepOutcome::kOk;
  PcgResult pcg;
};

struct StaticReport {
  bool converged = false;
  int iterations = 0;              // Newton iterations (one sparse LU each)
  double relative_residual = 0.0;  // |f_ext + f_el| / |f_ext| on the free DOFs
};

class ReferenceSolver {
 public:
  /// @param model must outlive the solver.
  /// @throws ValidationError for settings out of range.
  ReferenceSolver(const FemModel* model, const ReferenceSolverSettings& settings);

  /// Advances the state by one time step. Realtime-safe: allocates nothing.
  StepReport Step(BodyState* state) noexcept;

  /// Finds the static equilibrium under the external loads, starting from `state`'s positions;
  /// velocities are zeroed. Needs fixed nodes (returns unconverged otherwise). Not realtime:
  /// factorises and allocates. Unconverged, `state` holds the lowest-energy shape found.
  StaticReport SolveStatic(BodyState* state) noexcept;

  /// Elastic force on every node at positions x, N, (3 * num_nodes). Realtime-safe.
  /// @return the elastic energy at x, J (its negative gradient is the force).
  double ComputeElasticForces(const Eigen::VectorXd& x, Eigen::VectorXd* force_n) noexcept;

  const ReferenceSolverSettings& settings() const { return settings_; }
  const FemModel& model() const { return *model_; }

 private:
  void UpdateRotations(const Eigen::VectorXd& x);
  // Elastic plus external force at x (rotations updated to x's), fixed DOFs zeroed. @return the
  // potential energy at x, elastic energy plus load potential, J.
  double ComputeResidualForce(const Eigen::VectorXd& x, Eigen::VectorXd* force_n);
  // Solves system_ step_ = force_ on the free DOFs by sparse LU (static mode). @return false if
  // the factorisation failed or the step is not finite.
  bool SolveAssembled(bool first_factorisation);
  // A = mass_coefficient M + stiffness_coefficient K' with the current rotations.
  void AssembleSystem(double mass_coefficient, double stiffness_coefficient);
  // A = consistent tangent stiffness at x (rotations must be those of x).
  void AssembleTangent(const Eigen::VectorXd& x);
  double FreeNorm(const Eigen::VectorXd& v) const;

  const FemModel* model_;
  ReferenceSolverSettings settings_;
  BlockSparseMatrix3 system_;
  PcgSolver pcg_;
  // Scratch, sized at construction.
  std::vector<Mat3> rotations_;
  Eigen::VectorXd force_, rhs_, next_velocity_, next_position_, step_;
  // Static mode only.
  Eigen::SparseLU<Eigen::SparseMatrix<double>> static_lu_;
};

}  // namespace hapfem
