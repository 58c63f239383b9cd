// The paper's experiments as assertions (hapfem-accuracy reports the same runs as numbers).

#include "solver/experiments/experiments.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "solver/grouped_solver.h"
#include "solver/reference_solver.h"

namespace hapfem {
namespace {

// A lightly damped oscillator (one node, 10 rad/s, 0.5/s) let go 0.3 mm from its equilibrium:
// at its first turning point it is almost as far out and, sampled every ms, slower than 5e-5 m/s
// (the one-step test that measured a swinging beam as at rest). Rest must wait for the swing to
// die.
TEST(ExperimentsTest, RestIsNotATurningPoint) {
  constexpr double kOmega = 10.0, kDamping = 0.5, kDt = 1e-3, kStart = 3e-4;
  const auto step = [&](BodyState* s) {
    double& x = s->positions_m[0];
    double& v = s->velocities_m_per_s[0];
    v += kDt * (-kOmega * kOmega * x - kDamping * v);
    x += kDt * v;
  };
  BodyState state{Eigen::Vector3d(kStart, 0, 0), Eigen::Vector3d::Zero()};
  double slow_but_far = 0.0;  // farthest out while slower than 5e-5 m/s
  BodyState probe = state;
  for (int i = 0; i < 700; ++i) {
    step(&probe);
    if (std::abs(probe.velocities_m_per_s[0]) < 5e-5)
      slow_but_far = std::max(slow_but_far, std::abs(probe.positions_m[0]));
  }
  ASSERT_GT(slow_but_far, 0.5 * kStart);  // the old one-step test would have stopped there

  const experiments::RestCriterion criterion;
  const experiments::RestRun run = experiments::RunToRest(step, &state, criterion);
  ASSERT_TRUE(run.settled);
  // A swing that stays within drift_m of one point for a window has an amplitude below drift_m.
  EXPECT_LT(std::abs(state.positions_m[0]), criterion.drift_m);
}

TEST(ExperimentsTest, GroupedSolverApproachesTheReferenceAsGroupsGrow) {
  // The Fig. 2 beam as hapfem-accuracy runs it (16 x 4 x 4 cells). On a beam 2 cells across,
  // 8 groups of 2 x 2 x 2 cells are less accurate than 4: convergence in G needs groups of a
  // few cells at least.
  const FemModel model = experiments::MakeBeam({});
  BodyState reference = RestState(model), linear = RestState(model);
  ASSERT_TRUE(ReferenceSolver(&model, {}).SolveStatic(&reference).converged);
  ReferenceSolverSettings linear_settings;
  linear_settings.formulation = Formulation::kLinear;
  ASSERT_TRUE(ReferenceSolver(&model, linear_settings).SolveStatic(&linear).converged);
  const double deflection = experiments::TipDisplacement(model, reference).norm();
  ASSERT_GT(deflection, 0.10 * 0.4);  // large rotation: 10-30% of the length
  ASSERT_LT(deflection, 0.30 * 0.4);
  const double linear_error = experiments::CompareNodes(linear, reference).max_m / deflection;

  double previous = INFINITY;
  for (int groups : {2, 4, 8}) {
    GroupedSolverSettings settings;
    settings.partition.groups = groups;
    GroupedSolver solver(&model, settings);
    BodyState state = RestState(model);
    ASSERT_TRUE(experiments::RunToRest([&](BodyState* s) { solver.Step(s); }, &state).settled)
        << groups << " groups";
    const double error = experiments::CompareNodes(state, reference).max_m / deflection;
    std::printf("  %d groups: max node error %.4f of the tip deflection (linear FEM: %.4f)\n",
                groups, error, linear_error);
    EXPECT_LT(error, previous) << groups << " groups";
    EXPECT_LT(error, 0.25 * linear_error) << groups << " groups";
    previous = error;
  }
}

TEST(ExperimentsTest, CubeRecoversFromTwoHundredTimesItsWeight) {
  const experiments::CubeSpec spec;
  const FemModel model = experiments::MakeCube(spec);
  for (BindMode mode : {BindMode::kRobust, BindMode::kFaithful}) {
    GroupedSolverSettings settings;
    settings.partition = {PartitionMethod::kMetis, 4, 0};
    settings.bind_mode = mode;
    settings.bind_coefficient_n_per_m = 1.0;
    settings.bind_coefficient_n_per_m =
        0.5 * GroupedSolver(&model, settings).bind_bounds().sufficient_n_per_m;
    GroupedSolver solver(&model, settings);
    BodyState state = RestState(model);
    double peak = 0.0;
    for (int s = 0; s < 300; ++s) {
      solver.Step(&state);
      peak = std::max(peak, experiments::MaxDistanceFromRest(model, state));
    }
    solver.set_load_scale(0.0);
    for (int s = 0; s < 1000; ++s) solver.Step(&state);
    EXPECT_GT(peak, 0.05 * spec.edge_m);  // it was really deformed
    EXPECT_LE(experiments::MaxDistanceFromRest(model, state), 0.01 * spec.edge_m);
    EXPECT_TRUE(state.positions_m.allFinite());
    EXPECT_EQ(solver.resets(), 0);
  }
}

}  // namespace
}  // namespace hapfem
