// The reference solver's static mode against the large-deflection elastica (docs/ACCURACY.md,
// "Static mode"): slender cantilevers under their own weight, 1 m x 0.05 m x 0.05 m.

#include <array>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "solver/experiments/elastica.h"
#include "solver/experiments/experiments.h"
#include "solver/reference_solver.h"

namespace hapfem {
namespace {

TEST(ElasticaTest, SmallLoadsBendLikeEulerBernoulli) {
  // The linear cantilever's tip deflection under uniform load is k/8 L; the first nonlinear
  // correction is O(k^2), so 1e-3 relative at k = 0.01 is generous.
  const experiments::ElasticaTip tip = experiments::SolveCantileverElastica(0.01);
  EXPECT_NEAR(tip.across, 0.01 / 8, 1e-3 * 0.01 / 8);
  EXPECT_NEAR(tip.along, 1.0, 1e-5);
}

TEST(ElasticaTest, LargeLoadsCurlTheInextensibleBeamTowardTheLoad) {
  double previous = 0.0;
  for (double k : {0.5, 2.0, 10.0, 50.0, 200.0}) {
    const experiments::ElasticaTip tip = experiments::SolveCantileverElastica(k);
    EXPECT_GT(tip.across, previous) << "k = " << k;
    EXPECT_LT(tip.across, k / 8) << "k = " << k;  // the moment arm shortens as it bends
    EXPECT_LT(std::hypot(tip.along, tip.across), 1.0) << "k = " << k;  // inextensible
    previous = tip.across;
  }
  EXPECT_GT(previous, 0.9);  // at k = 200 the beam hangs almost straight down
}

experiments::SlenderBeamStatic Solve(double k, const std::array<int, 3>& cells) {
  const experiments::SlenderBeamStatic run = experiments::SolveSlenderBeamStatic(k, cells);
  std::printf(
      "  k = %4.1f  cells %3d x %d x %d: %s in %2d iterations, tip %.5f m, elastica %.5f m, "
      "ratio %.4f\n",
      k, cells[0], cells[1], cells[2], run.report.converged ? "converged" : "NOT converged",
      run.report.iterations, run.tip_deflection_m, run.elastica_m, run.ratio());
  return run;
}

TEST(StaticModeTest, SlenderCantileversConvergeTowardTheElastica) {
  // Linear tets lock in bending, so the coarse mesh is stiff (ratio 0.68-0.85); refining must
  // bring every load closer to the elastica.
  for (double k : {0.5, 2.0, 10.0}) {
    const experiments::SlenderBeamStatic coarse = Solve(k, {40, 2, 2});
    const experiments::SlenderBeamStatic fine = Solve(k, {80, 4, 4});
    ASSERT_TRUE(coarse.report.converged && fine.report.converged) << "k = " << k;
    EXPECT_LT(std::abs(fine.ratio() - 1), std::abs(coarse.ratio() - 1)) << "k = " << k;
  }
}

TEST(StaticModeTest, LargeDeflectionIsWithinThreePercentOfTheElastica) {
  // q L^3 / (E I) = 10: the tip drops 0.70 L. 120 x 6 x 6 cells (21,600 tets) is 1.7 % stiff.
  const experiments::SlenderBeamStatic run = Solve(10.0, {120, 6, 6});
  ASSERT_TRUE(run.report.converged);
  EXPECT_NEAR(run.ratio(), 1.0, 0.03);
}

TEST(StaticModeTest, ConvergesFromACompressedOrInvertedStart) {
  const FemModel model = experiments::MakeBeam(experiments::SlenderBeam(2.0, {40, 2, 2}));
  ReferenceSolverSettings settings;
  // The default 1e-6 of the load leaves tip differences of 5e-5 between starts on this slender
  // beam (its compliance amplifies the residual); the same equilibrium needs a tighter solve
  // (1e-10 is below what round-off lets the line search reach).
  settings.static_relative_tolerance = 1e-9;
  ReferenceSolver solver(&model, settings);
  BodyState from_rest = RestState(model);
  ASSERT_TRUE(solver.SolveStatic(&from_rest).converged);
  const double tip = experiments::TipDisplacement(model, from_rest).z();
  for (double squeeze : {0.5, -0.5}) {  // half its length; mirrored through the clamp
    BodyState state = RestState(model);
    for (int i = 0; i < model.num_nodes(); ++i) state.positions_m[3 * i] *= squeeze;
    const StaticReport report = solver.SolveStatic(&state);
    ASSERT_TRUE(report.converged) << "squeeze " << squeeze;
    EXPECT_NEAR(experiments::TipDisplacement(model, state).z(), tip, 1e-6 * std::abs(tip))
        << "squeeze " << squeeze;
  }
}

}  // namespace
}  // namespace hapfem
