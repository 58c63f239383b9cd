#include "solver/reference_solver.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "allocation_counter.h"
#include "solver/box_mesh.h"
#include "solver/energy.h"
#include "solver/experiments/experiments.h"
#include "solver/validation.h"

namespace hapfem {
namespace {

const Material kRubber{1e5, 0.3, 1000.0};

// A beam along x, clamped at x = 0.
FemModel Beam(const BoxMeshSpec& spec, const Material& material, const Vec3& gravity,
              const RayleighDamping& damping = {}) {
  TetMesh mesh = GenerateBoxMesh(spec);
  BoundaryConditions bc;
  bc.gravity_m_per_s2 = gravity;
  bc.fixed_nodes = NodesInBox(mesh, {Vec3(-1e-9, -1e9, -1e9), Vec3(1e-9, 1e9, 1e9)});
  return FemModel(std::move(mesh), material, damping, bc);
}

BoxMeshSpec SmallBeamSpec() { return {{6, 2, 2}, Vec3(0.3, 0.1, 0.1), Vec3(0, -0.05, -0.05), 6}; }

TEST(ReferenceSolverTest, RigidRotationProducesNoElasticForceUnlikeLinearFem) {
  const FemModel model(GenerateBoxMesh(SmallBeamSpec()), kRubber, {}, {});
  const Mat3 rotation =
      Eigen::AngleAxisd(M_PI / 2, Vec3(0.3, 0.2, 1.0).normalized()).toRotationMatrix();
  Eigen::VectorXd x(model.num_dofs());
  for (int i = 0; i < model.num_nodes(); ++i)
    NodeOf(x, i) = rotation * model.mesh().rest_positions()[i] + Vec3(0.5, -0.2, 1.0);
  // Force scale: E times an element face area times unit strain.
  const double typical = kRubber.youngs_modulus_pa * 0.05 * 0.05;

  Eigen::VectorXd force(model.num_dofs());
  ReferenceSolver corotated(&model, {});
  corotated.ComputeElasticForces(x, &force);
  EXPECT_LE(force.cwiseAbs().maxCoeff(), 1e-10 * typical);
  EXPECT_NEAR(ElasticEnergy(model, Formulation::kCorotated, x), 0.0, 1e-12);

  ReferenceSolverSettings linear_settings;
  linear_settings.formulation = Formulation::kLinear;
  ReferenceSolver linear(&model, linear_settings);
  linear.ComputeElasticForces(x, &force);
  EXPECT_GT(force.cwiseAbs().maxCoeff(), 0.1 * typical);
}

TEST(ReferenceSolverTest, SmallDeflectionCantileverApproachesEulerBernoulli) {
  // Slender beam (L/h = 10, so shear adds ~1% to the bending deflection) under its own weight,
  // stiff enough that the tip deflection is ~0.1% of L (small-deflection regime).
  const double length = 1.0, h = 0.1;
  const Material steel_like{1e9, 0.3, 1000.0};
  const double q = steel_like.density_kg_per_m3 * 9.81 * h * h;  // N/m
  const double inertia = std::pow(h, 4) / 12.0;                  // m^4
  const double euler_bernoulli =
      q * std::pow(length, 4) / (8 * steel_like.youngs_modulus_pa * inertia);

  double previous_error = INFINITY;
  std::printf("  cells (x,y,z)   tets    tip deflection m   Euler-Bernoulli m   ratio\n");
  for (const int n : {1, 2, 4, 6}) {
    const FemModel model = Beam({{10 * n, n, n}, Vec3(length, h, h), Vec3(0, -h / 2, -h / 2), 5},
                                steel_like, Vec3(0, 0, -9.81));
    ReferenceSolver solver(&model, {});
    BodyState state = RestState(model);
    const StaticReport report = solver.SolveStatic(&state);
    ASSERT_TRUE(report.converged) << "residual " << report.relative_residual;
    const double deflection = -experiments::TipDisplacement(model, state).z();
    const double error = std::abs(deflection / euler_bernoulli - 1.0);
    std::printf("  (%2d,%2d,%2d)  %7d    %.6e       %.6e        %.4f\n", 10 * n, n, n,
                model.mesh().num_tets(), deflection, euler_bernoulli, deflection / euler_bernoulli);
    EXPECT_LT(error, previous_error) << "no convergence under refinement at n = " << n;
    previous_error = error;
  }
  EXPECT_LT(previous_error, 0.10);
}

// Energy of a clamped beam released from a bent and twisted shape, no external force.
void ExpectEnergyNeverIncreases(Formulation formulation, const RayleighDamping& damping) {
  const FemModel model = Beam(SmallBeamSpec(), kRubber, Vec3::Zero(), damping);
  ReferenceSolverSettings settings;
  settings.formulation = formulation;
  settings.pcg.relative_tolerance = 1e-12;
  ReferenceSolver solver(&model, settings);
  BodyState state = RestState(model);
  for (int i = 0; i < model.num_nodes(); ++i) {
    const Vec3 p = model.mesh().rest_positions()[i];
    const double s = p.x() / 0.3;  // 0 at the clamp, 1 at the tip
    const Mat3 twist = Eigen::AngleAxisd(0.6 * s, Vec3::UnitX()).toRotationMatrix();
    NodeOf(state.positions_m, i) = twist * p + Vec3(0, 0, 0.04 * s * s);
  }
  double energy = TotalEnergy(model, formulation, state);
  const double initial = energy;
  ASSERT_GT(initial, 0);
  for (int step = 0; step < 400; ++step) {
    ASSERT_EQ(solver.Step(&state).outcome, StepOutcome::kOk) << "step " << step;
    const double next = TotalEnergy(model, formulation, state);
    // Allowance: PCG stops at a relative residual of 1e-12; 1e-9 of the initial energy covers it.
    ASSERT_LE(next, energy + 1e-9 * initial) << "energy grew at step " << step;
    energy = next;
  }
  EXPECT_LT(energy, 0.5 * initial);  // and it does dissipate
}

TEST(ReferenceSolverTest, EnergyNeverIncreasesWithMassDampingCorotated) {
  ExpectEnergyNeverIncreases(Formulation::kCorotated, {2.0, 0.0});
}
TEST(ReferenceSolverTest, EnergyNeverIncreasesWithStiffnessDampingCorotated) {
  ExpectEnergyNeverIncreases(Formulation::kCorotated, {0.0, 0.002});
}
TEST(ReferenceSolverTest, EnergyNeverIncreasesWithDampingLinear) {
  ExpectEnergyNeverIncreases(Formulation::kLinear, {2.0, 0.001});
}

TEST(ReferenceSolverTest, DampedDynamicsSettlesToTheStaticSolution) {
  const FemModel model = Beam(SmallBeamSpec(), kRubber, Vec3(0, 0, -9.81), {40.0, 0.0});
  ReferenceSolverSettings settings;
  settings.pcg.relative_tolerance = 1e-12;
  ReferenceSolver solver(&model, settings);
  BodyState dynamic = RestState(model), equilibrium = RestState(model);
  ASSERT_TRUE(solver.SolveStatic(&equilibrium).converged);
  for (int step = 0; step < 3000; ++step) solver.Step(&dynamic);
  const double tip = experiments::TipDisplacement(model, equilibrium).norm();
  ASSERT_GT(tip, 1e-3);
  EXPECT_LE((dynamic.positions_m - equilibrium.positions_m).cwiseAbs().maxCoeff(), 1e-4 * tip);
  for (int i : model.boundary().fixed_nodes) {
    EXPECT_EQ(NodeOf(dynamic.positions_m, i), NodeOf(model.rest_positions_m(), i));
  }
}

TEST(ReferenceSolverTest, FreeBodyFallsWithGravityConservingMomentum) {
  // No supports, no damping: internal forces cancel, so the centre of mass falls freely.
  const FemModel model(GenerateBoxMesh(SmallBeamSpec()), kRubber, {},
                       BoundaryConditions{{}, Vec3(0, 0, -9.81), {}});
  ReferenceSolverSettings settings;
  settings.pcg.relative_tolerance = 1e-12;
  ReferenceSolver solver(&model, settings);
  BodyState state = RestState(model);
  const int steps = 100;
  for (int s = 0; s < steps; ++s) ASSERT_EQ(solver.Step(&state).outcome, StepOutcome::kOk);
  Vec3 momentum = Vec3::Zero();
  for (int i = 0; i < model.num_nodes(); ++i)
    momentum += model.node_mass_kg()[i] * NodeOf(state.velocities_m_per_s, i);
  const Vec3 expected = model.total_mass_kg() * steps * settings.timestep_s * Vec3(0, 0, -9.81);
  EXPECT_LE((momentum - expected).norm(), 1e-9 * expected.norm());
  EXPECT_LE(ElasticEnergy(model, Formulation::kCorotated, state.positions_m), 1e-12);
}

TEST(ReferenceSolverTest, StepDoesNotAllocate) {
  const FemModel model = Beam(SmallBeamSpec(), kRubber, Vec3(0, 0, -9.81), {1.0, 0.001});
  ReferenceSolver solver(&model, {});
  BodyState state = RestState(model);
  solver.Step(&state);  // first step outside the scope: nothing is lazily allocated anyway
  testing::AllocationScope scope;
  for (int s = 0; s < 10; ++s) solver.Step(&state);
  EXPECT_EQ(scope.count(), 0);
}

TEST(ReferenceSolverTest, NonFiniteStepLeavesTheStateUnchanged) {
  const FemModel model = Beam(SmallBeamSpec(), kRubber, Vec3(0, 0, -9.81));
  ReferenceSolver solver(&model, {});
  BodyState state = RestState(model);
  state.velocities_m_per_s[10] = NAN;
  const Eigen::VectorXd before = state.positions_m;
  EXPECT_EQ(solver.Step(&state).outcome, StepOutcome::kNonFinite);
  EXPECT_EQ(state.positions_m, before);
}

TEST(ReferenceSolverTest, StaticModeNeedsSupports) {
  const FemModel model(GenerateBoxMesh(SmallBeamSpec()), kRubber, {},
                       BoundaryConditions{{}, Vec3(0, 0, -9.81), {}});
  ReferenceSolver solver(&model, {});
  BodyState state = RestState(model);
  EXPECT_FALSE(solver.SolveStatic(&state).converged);
}

TEST(ReferenceSolverTest, RejectsBadSettingsNamingTheKey) {
  const FemModel model(GenerateBoxMesh(SmallBeamSpec()), kRubber, {}, {});
  ReferenceSolverSettings s;
  s.timestep_s = 0;
  try {
    ReferenceSolver solver(&model, s);
    FAIL();
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.field(), "time.timestep_s");
    EXPECT_STREQ(e.what(), "time.timestep_s = 0: must be > 0");
  }
  s = {};
  s.pcg.max_iterations = 0;
  EXPECT_THROW(ReferenceSolver(&model, s), ValidationError);
}

}  // namespace
}  // namespace hapfem
