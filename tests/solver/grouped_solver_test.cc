#include "solver/grouped_solver.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "allocation_counter.h"
#include "solver/box_mesh.h"
#include "solver/energy.h"
#include "solver/reference_solver.h"
#include "solver/validation.h"

namespace hapfem {
namespace {

const Material kRubber{5e5, 0.3, 1000.0};

FemModel ClampedBeam(const Vec3& gravity, double alpha, const Material& material = kRubber) {
  TetMesh mesh = GenerateBoxMesh({{16, 4, 4}, Vec3(0.4, 0.1, 0.1), Vec3(0, -0.05, -0.05), 5});
  BoundaryConditions bc;
  bc.gravity_m_per_s2 = gravity;
  bc.fixed_nodes = NodesInBox(mesh, {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)});
  return FemModel(std::move(mesh), material, {alpha, 0.0}, bc);
}

GroupedSolverSettings Settings(int groups, BindMode mode = BindMode::kRobust) {
  GroupedSolverSettings s;
  s.partition.groups = groups;
  s.bind_mode = mode;
  return s;
}

TEST(GroupedSolverTest, RigidlyRotatedBodyStaysAtRest) {
  const FemModel model(GenerateBoxMesh({{8, 2, 2}, Vec3(0.4, 0.1, 0.1), Vec3::Zero(), 5}), kRubber,
                       {}, {});
  const Mat3 rotation =
      Eigen::AngleAxisd(M_PI / 2, Vec3(0.2, 1.0, -0.4).normalized()).toRotationMatrix();
  for (int groups : {1, 2, 4}) {
    GroupedSolver solver(&model, Settings(groups));
    BodyState state = RestState(model);
    for (int i = 0; i < model.num_nodes(); ++i)
      NodeOf(state.positions_m, i) = rotation * model.mesh().rest_positions()[i];
    const Eigen::VectorXd start = state.positions_m;
    for (int step = 0; step < 20; ++step)
      ASSERT_EQ(solver.Step(&state).outcome, GroupedOutcome::kOk);
    EXPECT_LE((state.positions_m - start).cwiseAbs().maxCoeff(), 1e-12) << groups << " groups";
    EXPECT_LE(state.velocities_m_per_s.cwiseAbs().maxCoeff(), 1e-9) << groups << " groups";
    EXPECT_LE(ElasticEnergy(model, Formulation::kCorotated, state.positions_m), 1e-15);
  }
}

TEST(GroupedSolverTest, RobustBindKeepsCopiesTogetherInMotionAndAtRest) {
  const FemModel model = ClampedBeam(Vec3(0, 0, -9.81), 5.0);
  GroupedSolver solver(&model, Settings(4));
  BodyState state = RestState(model);
  double worst_motion = 0.0;
  for (int step = 0; step < 300; ++step)
    worst_motion = std::max(worst_motion, solver.Step(&state).gap_m);
  for (int step = 0; step < 3000; ++step) solver.Step(&state);
  const double rest_gap = solver.Step(&state).gap_m;
  const double size = solver.object_size_m();
  std::printf("  gap / size: motion max %.3e, rest %.3e\n", worst_motion / size, rest_gap / size);
  EXPECT_LE(worst_motion, 1e-4 * size);
  EXPECT_LE(rest_gap, 1e-6 * size);
  EXPECT_EQ(solver.resets(), 0);
}

TEST(GroupedSolverTest, RobustStepIsTheStepTheFaithfulBindConvergesTo) {
  // Both binds solve the same coupled step; the faithful one by full solves of every group with
  // the forces it iterates, the robust one by the interface CG, which takes the interface
  // positions from its own products with F_j (float) and substitutes only the rest of each
  // factor. Run to convergence, they agree to the float digits of F_j's products.
  const FemModel model = ClampedBeam(Vec3(0, 0, -9.81), 5.0);
  GroupedSolverSettings robust = Settings(4), faithful = Settings(4, BindMode::kFaithful);
  robust.factor_precision = faithful.factor_precision = FactorPrecision::kDouble;
  robust.gap_tolerance_rel = 1e-9;
  faithful.bind_coefficient_n_per_m = 1.0;
  faithful.bind_coefficient_n_per_m =
      0.5 * GroupedSolver(&model, faithful).bind_bounds().sufficient_n_per_m;
  faithful.bind_iterations = 400;
  GroupedSolver a(&model, robust), b(&model, faithful);
  BodyState sa = RestState(model), sb = RestState(model);
  double worst = 0.0, gap = 0.0;
  for (int step = 0; step < 10; ++step) {
    a.Step(&sa);
    gap = std::max(gap, b.Step(&sb).gap_m);
    worst = std::max(worst, (sa.positions_m - sb.positions_m).cwiseAbs().maxCoeff());
  }
  const double displacement = (sb.positions_m - model.rest_positions_m()).cwiseAbs().maxCoeff();
  std::printf(
      "  robust vs faithful: largest difference %.3e of the displacement (faithful gap "
      "%.1e of the size)\n",
      worst / displacement, gap / b.object_size_m());
  EXPECT_LE(gap, 1e-9 * b.object_size_m());  // the faithful bind did converge
  EXPECT_LE(worst, 2e-6 * displacement);     // 2e-7 measured: float epsilon times a few
}

TEST(GroupedSolverTest, ThreadCountDoesNotChangeResults) {
  const FemModel model = ClampedBeam(Vec3(0, 0, -9.81), 1.0);
  for (BindMode mode : {BindMode::kRobust, BindMode::kFaithful}) {
    GroupedSolverSettings one = Settings(4, mode), two = Settings(4, mode);
    one.bind_coefficient_n_per_m = two.bind_coefficient_n_per_m = 1e4;
    two.threads = 2;
    GroupedSolver a(&model, one), b(&model, two);
    BodyState sa = RestState(model), sb = RestState(model);
    for (int step = 0; step < 50; ++step) {
      a.Step(&sa);
      b.Step(&sb);
    }
    EXPECT_EQ(sa.positions_m, sb.positions_m);  // bit for bit
    EXPECT_EQ(sa.velocities_m_per_s, sb.velocities_m_per_s);
  }
}

TEST(GroupedSolverTest, SinglePrecisionFactorsFollowTheDoubleOnes) {
  // The single-precision factors lose digits of the displacement u = y - X only: the tip
  // stays within 1e-4 of its deflection of the double-precision run, in motion and at rest.
  const FemModel model = ClampedBeam(Vec3(0, 0, -9.81), 5.0);
  GroupedSolverSettings single = Settings(4), dual = Settings(4);
  single.factor_precision = FactorPrecision::kSingle;
  dual.factor_precision = FactorPrecision::kDouble;
  GroupedSolver a(&model, single), b(&model, dual);
  BodyState sa = RestState(model), sb = RestState(model);
  double worst = 0.0, deflection = 0.0;
  for (int step = 0; step < 2000; ++step) {
    a.Step(&sa);
    b.Step(&sb);
    deflection = std::max(deflection, (sb.positions_m - model.rest_positions_m()).norm());
    worst = std::max(worst, (sa.positions_m - sb.positions_m).norm());
  }
  std::printf("  single vs double: largest difference %.3e of the largest displacement\n",
              worst / deflection);
  EXPECT_LE(worst, 1e-4 * deflection);
  EXPECT_EQ(a.resets(), 0);
}

TEST(GroupedSolverTest, StepDoesNotAllocate) {
  const FemModel model = ClampedBeam(Vec3(0, 0, -9.81), 1.0);
  for (BindMode mode : {BindMode::kRobust, BindMode::kFaithful}) {
    GroupedSolverSettings settings = Settings(4, mode);
    settings.bind_coefficient_n_per_m = 1e4;
    settings.threads = 2;
    GroupedSolver solver(&model, settings);
    BodyState state = RestState(model);
    solver.Step(&state);
    testing::AllocationScope scope;
    for (int step = 0; step < 10; ++step) solver.Step(&state);
    EXPECT_EQ(scope.count(), 0);
  }
}

TEST(GroupedSolverTest, NonFiniteStateIsResetToRestAndCounted) {
  const FemModel model = ClampedBeam(Vec3(0, 0, -9.81), 1.0);
  GroupedSolver solver(&model, Settings(2));
  BodyState state = RestState(model);
  state.velocities_m_per_s[40] = NAN;
  EXPECT_EQ(solver.Step(&state).outcome, GroupedOutcome::kReset);
  EXPECT_EQ(solver.resets(), 1);
  EXPECT_EQ(state.positions_m, model.rest_positions_m());
  EXPECT_TRUE(state.velocities_m_per_s.isZero());
  EXPECT_EQ(solver.Step(&state).outcome, GroupedOutcome::kOk);
}

TEST(GroupedSolverTest, RotationSpreadIndicatorMeasuresTheBodyAsItRests) {
  // The beam sags under its weight (tip 17 % of the length with 5x gravity, E = 2.5 MPa, the
  // Fig. 2 beam): with 2 groups its elements turn up to ~0.1 rad against their group's frame.
  const FemModel model = ClampedBeam(Vec3(0, 0, -5 * 9.81), 30.0, {2.5e6, 0.3, 1000.0});
  GroupedSolver solver(&model, Settings(2));
  BodyState state = RestState(model);
  const int pass = model.mesh().num_tets() / GroupedSolver::kSpreadTetsPerStep;  // 80 steps
  for (int s = 0; s < pass - 1; ++s) solver.Step(&state);
  EXPECT_EQ(solver.rotation_spread_rad(), 0.0);        // no pass complete yet
  for (int s = 0; s < 3000; ++s) solver.Step(&state);  // at rest after ~1500 steps
  // At rest the pass of the last 80 steps measured the body as it is now, with the solver's
  // own group rotations.
  std::vector<Mat3> rotations;
  for (int g = 0; g < solver.num_groups(); ++g)
    rotations.push_back(solver.group_rotation(g).toRotationMatrix());
  const double now = MaxRotationSpread(model, solver.group_of_tet(), rotations, state.positions_m);
  EXPECT_GT(now, 0.05);
  EXPECT_NEAR(solver.rotation_spread_rad(), now, 1e-3 * now);
  // The solver's rotations are those fitted to the rest shape it holds, for either fit. It fits
  // its prediction: the shape plus dt^2 g / (1 + dt alpha), 5e-5 m, on the free copies only,
  // which turns a 0.2 m group by about 1e-4 rad.
  for (RotationFit fit : {RotationFit::kShapeMatching, RotationFit::kDeformationGradient}) {
    GroupedSolverSettings settings = Settings(2);
    settings.rotation_fit = fit;
    GroupedSolver fitted(&model, settings);
    BodyState resting = state;
    for (int s = 0; s < 3 * pass; ++s) fitted.Step(&resting);
    EXPECT_NEAR(
        MaxRotationSpread(model, fitted.group_of_tet(),
                          FittedGroupRotations(model, fitted.group_of_tet(), fitted.num_groups(),
                                               fit, resting.positions_m),
                          resting.positions_m),
        fitted.rotation_spread_rad(), 5e-4)
        << static_cast<int>(fit);
  }
  solver.ResetToRest(&state);
  EXPECT_EQ(solver.rotation_spread_rad(), 0.0);
}

TEST(GroupedSolverTest, FaithfulBindDivergesAboveTheBoundAndRobustDoesNot) {
  const FemModel model = ClampedBeam(Vec3(0, 0, -9.81), 1.0);
  GroupedSolverSettings probe = Settings(4, BindMode::kFaithful);
  probe.bind_coefficient_n_per_m = 1.0;
  const BindBounds bounds = GroupedSolver(&model, probe).bind_bounds();
  std::printf("  bind bound: sufficient %.4g N/m, sharp at rest %.4g N/m\n",
              bounds.sufficient_n_per_m, bounds.sharp_at_rest_n_per_m);
  ASSERT_GT(bounds.sharp_at_rest_n_per_m, 0);
  EXPECT_LE(bounds.sufficient_n_per_m, bounds.sharp_at_rest_n_per_m * (1 + 1e-9));
  const auto final_gap = [&](double k, BindMode mode, int64_t* resets) {
    GroupedSolverSettings s = Settings(4, mode);
    s.bind_coefficient_n_per_m = k;
    s.bind_iterations = 30;
    GroupedSolver solver(&model, s);
    BodyState state = RestState(model);
    double gap = 0.0;
    for (int step = 0; step < 100; ++step) gap = solver.Step(&state).gap_m;
    *resets = solver.resets();
    return gap;
  };
  int64_t resets = 0;
  const double below = final_gap(0.5 * bounds.sharp_at_rest_n_per_m, BindMode::kFaithful, &resets);
  EXPECT_EQ(resets, 0);
  const double above = final_gap(1.5 * bounds.sharp_at_rest_n_per_m, BindMode::kFaithful, &resets);
  EXPECT_TRUE(resets > 0 || above > 1e3 * below) << "above " << above << " below " << below;
  const double robust = final_gap(1.5 * bounds.sharp_at_rest_n_per_m, BindMode::kRobust, &resets);
  EXPECT_EQ(resets, 0);
  EXPECT_LE(robust, 1e-4 * 0.42);
}

TEST(GroupedSolverTest, RejectsStiffnessDampingAndMissingFaithfulCoefficient) {
  TetMesh mesh = GenerateBoxMesh({{4, 1, 1}, Vec3(0.4, 0.1, 0.1), Vec3::Zero(), 5});
  const FemModel damped(mesh, kRubber, {0.0, 0.01}, {});
  EXPECT_THROW(GroupedSolver(&damped, Settings(2)), ValidationError);
  const FemModel model(mesh, kRubber, {}, {});
  try {
    GroupedSolver solver(&model, Settings(2, BindMode::kFaithful));
    FAIL();
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.field(), "grouped_solver.bind_coefficient_n_per_m");
  }
}

}  // namespace
}  // namespace hapfem
