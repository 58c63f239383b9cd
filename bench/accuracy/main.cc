// hapfem-accuracy: the paper's experiments as numbers (docs/ACCURACY.md).
//   Fig. 2  beam under 5x its weight at rest: grouped (1, 2, 4, 8 groups, both bind modes),
//           the corotated reference and linear FEM, errors relative to the reference.
//   Fig. 3  cube hanging under 200x its weight, released: recovery to rest.
//   bind_sweep  faithful k from below to above its stability bound, and robust on the same scene.
//   static_convergence  the static mode on a slender cantilever against the elastica.
//   large_deflection  fixed and automatic group counts on the Fig. 2 beam and slender cantilevers.
// Writes JSON (stdout, or --json FILE) and a Markdown report (--markdown FILE).
//
//   build/release/bench/accuracy/hapfem-accuracy --json accuracy.json --markdown docs/ACCURACY.md

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "solver/energy.h"
#include "solver/experiments/experiments.h"
#include "solver/group_count.h"
#include "solver/grouped_solver.h"
#include "solver/io/scene.h"
#include "solver/reference_solver.h"

namespace {

using namespace hapfem;
using experiments::BeamSpec;
using experiments::CubeSpec;

// Faithful mode settings used where no sweep is done: the paper gives neither k nor the
// iteration count; half the sufficient bound and 10 iterations converge on every scene here.
constexpr double kFaithfulFractionOfBound = 0.5;
constexpr int kFaithfulIterations = 10;

const char* ModeName(BindMode m) {
  return m == BindMode::kRobust ? "grouped-robust" : "grouped-faithful";
}

GroupedSolverSettings Grouped(int groups, BindMode mode, const FemModel& model) {
  GroupedSolverSettings s;
  s.partition.groups = groups;
  s.bind_mode = mode;
  if (mode == BindMode::kFaithful) {
    GroupedSolverSettings probe = s;
    probe.bind_coefficient_n_per_m = 1.0;
    const double bound = GroupedSolver(&model, probe).bind_bounds().sufficient_n_per_m;
    s.bind_coefficient_n_per_m = bound > 0 ? kFaithfulFractionOfBound * bound : 1.0;
    s.bind_iterations = kFaithfulIterations;
  }
  return s;
}

struct Fig2Row {
  std::string method;
  int groups;
  Vec3 tip;
  double tip_error_rel, max_error_rel, rms_error_rel;
  int steps;
  bool settled;
};

std::vector<Fig2Row> RunFig2(const BeamSpec& spec, BodyState* reference_out) {
  const FemModel model = experiments::MakeBeam(spec);
  std::vector<Fig2Row> rows;
  BodyState reference = RestState(model);
  ReferenceSolver corotated(&model, {});
  corotated.SolveStatic(&reference);
  const Vec3 ref_tip = experiments::TipDisplacement(model, reference);
  const auto add = [&](const std::string& method, int groups, const BodyState& s, int steps,
                       bool settled) {
    const Vec3 tip = experiments::TipDisplacement(model, s);
    const experiments::NodeErrors e = experiments::CompareNodes(s, reference);
    rows.push_back({method, groups, tip, (tip - ref_tip).norm() / ref_tip.norm(),
                    e.max_m / ref_tip.norm(), e.rms_m / ref_tip.norm(), steps, settled});
  };
  add("corotated-reference", 0, reference, 0, true);

  ReferenceSolverSettings linear_settings;
  linear_settings.formulation = Formulation::kLinear;
  ReferenceSolver linear(&model, linear_settings);
  BodyState linear_state = RestState(model);
  linear.SolveStatic(&linear_state);
  add("linear", 0, linear_state, 0, true);

  // Robust with double- and single-precision factors (the accuracy effect of the latter), and
  // faithful.
  for (auto [mode, precision] : {std::pair{BindMode::kRobust, FactorPrecision::kDouble},
                                 std::pair{BindMode::kRobust, FactorPrecision::kSingle},
                                 std::pair{BindMode::kFaithful, FactorPrecision::kDouble}}) {
    for (int groups : {1, 2, 4, 8}) {
      GroupedSolverSettings settings = Grouped(groups, mode, model);
      settings.factor_precision = precision;
      GroupedSolver solver(&model, settings);
      BodyState state = RestState(model);
      const experiments::RestRun run =
          experiments::RunToRest([&](BodyState* s) { solver.Step(s); }, &state);
      add(std::string(ModeName(mode)) +
              (precision == FactorPrecision::kSingle ? "-single-factors" : ""),
          groups, state, run.steps, run.settled);
    }
  }
  *reference_out = reference;
  return rows;
}

struct Fig3Result {
  std::string mode;
  double max_distance_from_rest_rel, peak_distance_rel, seconds_to_recover;
  bool nan_seen;
};

Fig3Result RunFig3(const CubeSpec& spec, BindMode mode, int groups) {
  const FemModel model = experiments::MakeCube(spec);
  GroupedSolver solver(&model, Grouped(groups, mode, model));
  BodyState state = RestState(model);
  const double dt = solver.settings().timestep_s;
  const int load_steps = 300, release_steps = 3000;
  double peak = 0.0;
  for (int s = 0; s < load_steps; ++s) {
    solver.Step(&state);
    peak = std::max(peak, experiments::MaxDistanceFromRest(model, state));
  }
  solver.set_load_scale(0.0);
  double recovered_at = -1.0;
  for (int s = 0; s < release_steps; ++s) {
    solver.Step(&state);
    const double d = experiments::MaxDistanceFromRest(model, state);
    if (d <= 0.01 * spec.edge_m) {
      if (recovered_at < 0) recovered_at = (s + 1) * dt;
    } else {
      recovered_at = -1.0;  // recovered means: and stayed within 1% until the end
    }
  }
  return {ModeName(mode), experiments::MaxDistanceFromRest(model, state) / spec.edge_m,
          peak / spec.edge_m, recovered_at, solver.resets() > 0};
}

struct SweepRow {
  double k, bound;
  bool diverged_faithful, diverged_robust;
  double final_gap_rel_faithful, final_gap_rel_robust;
};

std::vector<SweepRow> RunBindSweep(const BeamSpec& spec, int groups) {
  const FemModel model = experiments::MakeBeam(spec);
  GroupedSolverSettings probe = Grouped(groups, BindMode::kFaithful, model);
  const BindBounds bounds = GroupedSolver(&model, probe).bind_bounds();
  std::vector<SweepRow> rows;
  const auto run = [&](GroupedSolverSettings s, double* gap_rel) {
    GroupedSolver solver(&model, s);
    BodyState state = RestState(model);
    double gap = 0.0;
    for (int step = 0; step < 300; ++step) gap = solver.Step(&state).gap_m;
    *gap_rel = gap / solver.object_size_m();
    // Diverged: the health check had to reset the body, or the copies drifted apart.
    return solver.resets() > 0 || !(*gap_rel < 1e-2);
  };
  for (double fraction : {0.1, 0.5, 0.9, 1.1, 1.5, 3.0}) {
    SweepRow row{};
    row.k = fraction * bounds.sharp_at_rest_n_per_m;
    row.bound = bounds.sharp_at_rest_n_per_m;
    GroupedSolverSettings faithful = probe;
    faithful.bind_coefficient_n_per_m = row.k;
    faithful.bind_iterations = 30;
    row.diverged_faithful = run(faithful, &row.final_gap_rel_faithful);
    GroupedSolverSettings robust = faithful;
    robust.bind_mode = BindMode::kRobust;
    row.diverged_robust = run(robust, &row.final_gap_rel_robust);
    rows.push_back(row);
  }
  return rows;
}

std::string Fixed(double value, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Cost of the bind at equal gap: the Fig. 2 beam released from rest, 300 steps, 4 groups.
struct CostRow {
  std::string mode;
  int iterations;  // faithful: bind iterations; robust: max CG iterations seen
  double median_step_ms, max_gap_rel;
};

std::vector<CostRow> RunBindCost(const BeamSpec& spec) {
  const FemModel model = experiments::MakeBeam(spec);
  const auto run = [&](const GroupedSolverSettings& s, int* max_iterations) {
    GroupedSolver solver(&model, s);
    BodyState state = RestState(model);
    std::vector<double> ms;
    double gap = 0.0;
    *max_iterations = 0;
    for (int step = 0; step < 300; ++step) {
      const auto start = std::chrono::steady_clock::now();
      const GroupedStepReport r = solver.Step(&state);
      ms.push_back(1e3 *
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      gap = std::max(gap, r.gap_m);
      *max_iterations = std::max(*max_iterations, r.bind_iterations);
    }
    return std::make_pair(Median(ms), gap / solver.object_size_m());
  };
  std::vector<CostRow> rows;
  GroupedSolverSettings robust = Grouped(4, BindMode::kRobust, model);
  int iterations = 0;
  auto [robust_ms, robust_gap] = run(robust, &iterations);
  rows.push_back({"grouped-robust", iterations, robust_ms, robust_gap});
  GroupedSolverSettings faithful = Grouped(4, BindMode::kFaithful, model);
  faithful.bind_coefficient_n_per_m =
      0.9 * GroupedSolver(&model, faithful).bind_bounds().sharp_at_rest_n_per_m;
  for (int n : {10, 40, 160, 640}) {
    faithful.bind_iterations = n;
    auto [ms, gap] = run(faithful, &iterations);
    rows.push_back({"grouped-faithful", n, ms, gap});
    if (gap <= robust_gap) break;
  }
  return rows;
}

// Large deflection: the grouped solver brought to rest against the reference's equilibrium, for
// fixed group counts and the automatic one, on the Fig. 2 beam and the slender cantilever.
struct LargeDeflectionRow {
  std::string scene;
  int groups;
  bool automatic;
  double rotation_spread_rad;  // automatic only: the chosen count's, at the equilibrium
  double tip_error_rel, energy_ratio;
  int steps;
  bool settled;
};

std::vector<LargeDeflectionRow> RunLargeDeflection() {
  const std::vector<std::pair<std::string, BeamSpec>> scenes = {
      {"fig2 beam", BeamSpec{}},
      {"slender qL^3/EI = 2", experiments::SlenderBeam(2.0, {40, 2, 2})},
      {"slender qL^3/EI = 10", experiments::SlenderBeam(10.0, {40, 2, 2})}};
  std::vector<LargeDeflectionRow> rows;
  for (const auto& [name, spec] : scenes) {
    const FemModel model = experiments::MakeBeam(spec);
    BodyState reference = RestState(model);
    ReferenceSolver(&model, {}).SolveStatic(&reference);
    const Vec3 ref_tip = experiments::TipDisplacement(model, reference);
    const double ref_energy = ElasticEnergy(model, Formulation::kCorotated, reference.positions_m);
    // The 1 m beam at rest wanders by up to 1e-5 m per second under the bind's jitter: rest is
    // judged relative to the deflection (3e-5 of it, 2e-6 m on the Fig. 2 beam).
    experiments::RestCriterion rest;
    rest.drift_m = 3e-5 * ref_tip.norm();
    const GroupCountChoice choice =
        ChooseGroupCount(model, {}, GroupedSolverSettings{}.rotation_fit);
    std::vector<std::pair<int, bool>> counts = {{1, false}, {2, false},  {4, false},
                                                {8, false}, {16, false}, {choice.groups, true}};
    for (const auto& [groups, automatic] : counts) {
      GroupedSolverSettings settings = Grouped(groups, BindMode::kRobust, model);
      GroupedSolver solver(&model, settings);
      BodyState state = RestState(model);
      const experiments::RestRun run =
          experiments::RunToRest([&](BodyState* s) { solver.Step(s); }, &state, rest);
      rows.push_back(
          {name, groups, automatic, automatic ? choice.candidates.back().rotation_spread_rad : 0.0,
           (experiments::TipDisplacement(model, state) - ref_tip).norm() / ref_tip.norm(),
           ElasticEnergy(model, Formulation::kCorotated, state.positions_m) / ref_energy, run.steps,
           run.settled});
    }
  }
  return rows;
}

// Large strain: the soft dome brought to rest against the reference's equilibrium, METIS
// groups, both rotation fits.
struct SoftBodyRow {
  double youngs_modulus_pa;
  int groups;
  bool automatic;
  RotationFit fit;
  double max_error_rel;  // largest node error / largest reference displacement
  double rms_error_rel;  // rms node error / largest reference displacement
  double max_displacement_m;
  int steps;
  bool settled;
};

const char* FitName(RotationFit fit) {
  return fit == RotationFit::kShapeMatching ? "shape_matching" : "deformation_gradient";
}

std::vector<SoftBodyRow> RunSoftBody() {
  std::vector<SoftBodyRow> rows;
  for (double youngs : {5e3, 5e4}) {
    experiments::SoftDomeSpec spec;
    spec.youngs_modulus_pa = youngs;
    const FemModel model = experiments::MakeSoftDome(spec);
    BodyState reference = RestState(model);
    ReferenceSolver(&model, {}).SolveStatic(&reference);
    const double displacement = experiments::MaxDistanceFromRest(model, reference);
    experiments::RestCriterion rest;
    rest.drift_m = 3e-5 * displacement;
    for (RotationFit fit : {RotationFit::kShapeMatching, RotationFit::kDeformationGradient}) {
      const PartitionSettings metis{PartitionMethod::kMetis, 0, 0};
      const int automatic = ChooseGroupCount(model, metis, fit).groups;
      std::vector<std::pair<int, bool>> counts = {{4, false},  {8, false},  {16, false},
                                                  {32, false}, {64, false}, {automatic, true}};
      for (const auto& [groups, is_auto] : counts) {
        GroupedSolverSettings settings = Grouped(groups, BindMode::kRobust, model);
        settings.partition.method = PartitionMethod::kMetis;
        settings.rotation_fit = fit;
        GroupedSolver solver(&model, settings);
        BodyState state = RestState(model);
        const experiments::RestRun run =
            experiments::RunToRest([&](BodyState* s) { solver.Step(s); }, &state, rest);
        const experiments::NodeErrors errors = experiments::CompareNodes(state, reference);
        rows.push_back({youngs, groups, is_auto, fit, errors.max_m / displacement,
                        errors.rms_m / displacement, displacement, run.steps, run.settled});
      }
    }
  }
  return rows;
}

// The static mode on the slender cantilever against the elastica, per load and mesh.
struct StaticRow {
  double load_parameter;
  std::array<int, 3> cells;
  experiments::SlenderBeamStatic run;
  double seconds;
};

std::vector<StaticRow> RunStaticConvergence() {
  std::vector<StaticRow> rows;
  for (double k : {0.5, 2.0, 10.0}) {
    for (int n : {2, 4, 6, 8}) {
      const std::array<int, 3> cells = {20 * n, n, n};
      const auto start = std::chrono::steady_clock::now();
      const experiments::SlenderBeamStatic run = experiments::SolveSlenderBeamStatic(k, cells);
      rows.push_back(
          {k, cells, run,
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
    }
  }
  return rows;
}

// The robust bind's gap on every shipped scene, in motion and at rest.
struct SceneGapRow {
  std::string scene;
  double motion_gap_rel, rest_gap_rel, median_step_ms;
};

std::vector<SceneGapRow> RunSceneGaps(const std::string& configs_dir) {
  std::vector<SceneGapRow> rows;
  for (const char* name : {"beam.toml", "beam_fine.toml", "cube.toml"}) {
    const io::Scene scene = io::LoadScene(configs_dir + "/" + name);
    std::unique_ptr<GroupedSolver> solver = io::MakeGroupedSolver(scene);
    BodyState state = RestState(*scene.model);
    std::vector<double> ms;
    double motion = 0.0, rest = 0.0;
    for (int s = 0; s < 500; ++s) {
      const auto start = std::chrono::steady_clock::now();
      motion = std::max(motion, solver->Step(&state).gap_m);
      ms.push_back(1e3 *
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    io::MakeReferenceSolver(scene)->SolveStatic(&state);  // start at equilibrium, then settle
    for (int s = 0; s < 500; ++s) rest = solver->Step(&state).gap_m;
    const double size = solver->object_size_m();
    rows.push_back({name, motion / size, rest / size, Median(ms)});
  }
  return rows;
}

struct Results {
  BeamSpec beam;
  CubeSpec cube;
  std::vector<Fig2Row> fig2;
  std::vector<Fig3Result> fig3;
  std::vector<SweepRow> sweep;
  std::vector<CostRow> cost;
  std::vector<SceneGapRow> scenes;
  std::vector<StaticRow> statics;
  std::vector<LargeDeflectionRow> large;
  std::vector<SoftBodyRow> soft;
};

std::string Json(const Results& results) {
  const auto& [beam, cube, fig2, fig3, sweep, cost, scenes, statics, large, soft] = results;
  std::ostringstream j;
  j.precision(6);
  j << "{\n  \"fig2_beam\": {\"size_m\": [" << beam.size_m.x() << ", " << beam.size_m.y() << ", "
    << beam.size_m.z() << "], \"cells\": [" << beam.cells[0] << ", " << beam.cells[1] << ", "
    << beam.cells[2] << "], \"youngs_modulus_pa\": " << beam.material.youngs_modulus_pa
    << ", \"poisson_ratio\": " << beam.material.poisson_ratio
    << ", \"density_kg_per_m3\": " << beam.material.density_kg_per_m3
    << ", \"load_factor\": " << beam.load_factor << "},\n  \"fig2\": [\n";
  for (size_t i = 0; i < fig2.size(); ++i) {
    const Fig2Row& r = fig2[i];
    j << "    {\"method\": \"" << r.method << "\", \"groups\": " << r.groups
      << ", \"tip_displacement_m\": " << r.tip.norm() << ", \"tip_error_rel\": " << r.tip_error_rel
      << ", \"max_error_rel\": " << r.max_error_rel << ", \"rms_error_rel\": " << r.rms_error_rel
      << ", \"steps_to_rest\": " << r.steps << ", \"settled\": " << (r.settled ? "true" : "false")
      << "}" << (i + 1 < fig2.size() ? "," : "") << "\n";
  }
  j << "  ],\n  \"fig3\": {\n";
  for (size_t i = 0; i < fig3.size(); ++i) {
    const Fig3Result& r = fig3[i];
    j << "    \"" << r.mode
      << "\": {\"max_distance_from_rest_rel\": " << r.max_distance_from_rest_rel
      << ", \"peak_distance_rel\": " << r.peak_distance_rel
      << ", \"seconds_to_recover\": " << r.seconds_to_recover
      << ", \"nan_seen\": " << (r.nan_seen ? "true" : "false") << "}"
      << (i + 1 < fig3.size() ? "," : "") << "\n";
  }
  j << "  },\n  \"bind_sweep\": [\n";
  for (size_t i = 0; i < sweep.size(); ++i) {
    const SweepRow& r = sweep[i];
    j << "    {\"k\": " << r.k << ", \"bound\": " << r.bound
      << ", \"diverged_faithful\": " << (r.diverged_faithful ? "true" : "false")
      << ", \"diverged_robust\": " << (r.diverged_robust ? "true" : "false")
      << ", \"final_gap_rel\": " << r.final_gap_rel_robust
      << ", \"final_gap_rel_faithful\": " << r.final_gap_rel_faithful << "}"
      << (i + 1 < sweep.size() ? "," : "") << "\n";
  }
  j << "  ],\n  \"bind_cost\": [\n";
  for (size_t i = 0; i < cost.size(); ++i) {
    j << "    {\"method\": \"" << cost[i].mode << "\", \"iterations\": " << cost[i].iterations
      << ", \"step_ms_median\": " << cost[i].median_step_ms
      << ", \"max_gap_rel\": " << cost[i].max_gap_rel << "}" << (i + 1 < cost.size() ? "," : "")
      << "\n";
  }
  j << "  ],\n  \"scene_gaps\": [\n";
  for (size_t i = 0; i < scenes.size(); ++i) {
    j << "    {\"scene\": \"" << scenes[i].scene
      << "\", \"motion_gap_rel\": " << scenes[i].motion_gap_rel
      << ", \"rest_gap_rel\": " << scenes[i].rest_gap_rel
      << ", \"step_ms_median\": " << scenes[i].median_step_ms << "}"
      << (i + 1 < scenes.size() ? "," : "") << "\n";
  }
  j << "  ],\n  \"static_convergence\": [\n";
  for (size_t i = 0; i < statics.size(); ++i) {
    const StaticRow& r = statics[i];
    j << "    {\"load_parameter\": " << r.load_parameter << ", \"cells\": [" << r.cells[0] << ", "
      << r.cells[1] << ", " << r.cells[2]
      << "], \"converged\": " << (r.run.report.converged ? "true" : "false")
      << ", \"iterations\": " << r.run.report.iterations
      << ", \"relative_residual\": " << r.run.report.relative_residual
      << ", \"seconds\": " << r.seconds << ", \"tip_deflection_m\": " << r.run.tip_deflection_m
      << ", \"elastica_m\": " << r.run.elastica_m << ", \"ratio_to_elastica\": " << r.run.ratio()
      << "}" << (i + 1 < statics.size() ? "," : "") << "\n";
  }
  j << "  ],\n  \"large_deflection\": [\n";
  for (size_t i = 0; i < large.size(); ++i) {
    const LargeDeflectionRow& r = large[i];
    j << "    {\"scene\": \"" << r.scene << "\", \"groups\": " << r.groups
      << ", \"automatic\": " << (r.automatic ? "true" : "false");
    if (r.automatic) j << ", \"rotation_spread_rad\": " << r.rotation_spread_rad;
    j << ", \"tip_error_rel\": " << r.tip_error_rel << ", \"energy_ratio\": " << r.energy_ratio
      << ", \"steps_to_rest\": " << r.steps << ", \"settled\": " << (r.settled ? "true" : "false")
      << "}" << (i + 1 < large.size() ? "," : "") << "\n";
  }
  j << "  ],\n  \"soft_body\": [\n";
  for (size_t i = 0; i < soft.size(); ++i) {
    const SoftBodyRow& r = soft[i];
    j << "    {\"youngs_modulus_pa\": " << r.youngs_modulus_pa << ", \"groups\": " << r.groups
      << ", \"automatic\": " << (r.automatic ? "true" : "false") << ", \"rotation_fit\": \""
      << FitName(r.fit) << "\", \"max_error_rel\": " << r.max_error_rel
      << ", \"rms_error_rel\": " << r.rms_error_rel
      << ", \"max_displacement_m\": " << r.max_displacement_m << ", \"steps_to_rest\": " << r.steps
      << ", \"settled\": " << (r.settled ? "true" : "false") << "}"
      << (i + 1 < soft.size() ? "," : "") << "\n";
  }
  j << "  ]\n}\n";
  return j.str();
}

std::string Markdown(const Results& results) {
  const auto& [beam, cube, fig2, fig3, sweep, cost, scenes, statics, large, soft] = results;
  const experiments::RestCriterion rest;
  std::ostringstream m;
  char line[512];
  m << "# Accuracy: the paper's experiments as numbers\n\n"
    << "Generated by `build/release/bench/accuracy/hapfem-accuracy --markdown docs/ACCURACY.md` "
    << "(Release build, this project's 2-core machine; timings vary about 30% between runs). "
    << "docs/SOLVER.md discusses these results.\n\n";
  m << "## Fig. 2: beam under " << beam.load_factor << "x its weight, at rest\n\n"
    << "Beam " << beam.size_m.x() << " x " << beam.size_m.y() << " x " << beam.size_m.z() << " m, "
    << beam.cells[0] << " x " << beam.cells[1] << " x " << beam.cells[2]
    << " cells x 5 tets, E = " << beam.material.youngs_modulus_pa
    << " Pa, nu = " << beam.material.poisson_ratio << ", rho = " << beam.material.density_kg_per_m3
    << " kg/m^3, clamped at x = 0. Errors are relative to the reference "
    << "tip deflection. Grouped runs are damped dynamics brought to rest (every node within "
    << rest.drift_m << " m of where it was " << rest.window_steps
    << " steps before); the reference and linear FEM are static solves.\n\n"
    << "| method | groups | tip displacement, m | tip error | max node error | RMS node error | "
       "steps to rest (window included) |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (const Fig2Row& r : fig2) {
    std::snprintf(
        line, sizeof line, "| %s | %s | %.5f | %.4f | %.4f | %.4f | %s |\n", r.method.c_str(),
        r.groups ? std::to_string(r.groups).c_str() : "-", r.tip.norm(), r.tip_error_rel,
        r.max_error_rel, r.rms_error_rel,
        r.groups ? (std::to_string(r.steps) + (r.settled ? "" : " (not settled)")).c_str() : "-");
    m << line;
  }
  m << "\n## Fig. 3: cube under " << cube.load_factor << "x its weight, released\n\n"
    << "Cube " << cube.edge_m << " m, " << cube.cells
    << "^3 cells x 5 tets, E = " << cube.material.youngs_modulus_pa
    << " Pa, hanging from its clamped top face; loaded 0.3 s, then all load removed for 3 s.\n\n"
    << "| mode | peak distance from rest / edge | final distance / edge | seconds to recover (<= "
       "1% edge) | NaN or reset |\n"
    << "|---|---|---|---|---|\n";
  for (const Fig3Result& r : fig3) {
    std::snprintf(line, sizeof line, "| %s | %.4f | %.2e | %.3f | %s |\n", r.mode.c_str(),
                  r.peak_distance_rel, r.max_distance_from_rest_rel, r.seconds_to_recover,
                  r.nan_seen ? "yes" : "no");
    m << line;
  }
  m << "\n## The limitation: bind coefficient sweep (Fig. 2 beam, 4 groups, 30 iterations, 300 "
       "steps)\n\n"
    << "| k, N/m | k / sharp bound | faithful diverged | faithful final gap / size | robust "
       "diverged | robust final gap / size |\n"
    << "|---|---|---|---|---|---|\n";
  for (const SweepRow& r : sweep) {
    std::snprintf(line, sizeof line, "| %.4g | %.2f | %s | %.2e | %s | %.2e |\n", r.k,
                  r.k / r.bound, r.diverged_faithful ? "yes" : "no", r.final_gap_rel_faithful,
                  r.diverged_robust ? "yes" : "no", r.final_gap_rel_robust);
    m << line;
  }
  m << "\n## Cost of the bind at equal gap (Fig. 2 beam, 4 groups, released from rest, 300 "
       "steps)\n\n"
    << "Faithful at k = 0.9 x the sharp bound (its fastest-converging safe setting), iterations "
       "doubled "
    << "until its largest gap is no worse than the robust one. Wall-clock medians of one run on "
       "this machine.\n\n"
    << "| mode | iterations | median step, ms | max gap / size |\n|---|---|---|---|\n";
  for (const CostRow& r : cost) {
    std::snprintf(line, sizeof line, "| %s | %d%s | %.3f | %.2e |\n", r.mode.c_str(), r.iterations,
                  r.mode == "grouped-robust" ? " (max CG)" : "", r.median_step_ms, r.max_gap_rel);
    m << line;
  }
  m << "\n## Robust bind on the shipped scenes (default settings)\n\n"
    << "In motion: the first 500 steps from rest under gravity. At rest: 500 steps from the "
       "reference "
    << "solver's static equilibrium.\n\n"
    << "| scene | max gap / size in motion | gap / size at rest | median step, ms "
       "|\n|---|---|---|---|\n";
  for (const SceneGapRow& r : scenes) {
    std::snprintf(line, sizeof line, "| %s | %.2e | %.2e | %.3f |\n", r.scene.c_str(),
                  r.motion_gap_rel, r.rest_gap_rel, r.median_step_ms);
    m << line;
  }
  m << "\n## Large deflection: group counts, fixed and automatic\n\n"
    << "The robust grouped solver from rest, brought to rest (every node within 3e-5 of the "
       "reference tip deflection of where it was "
    << rest.window_steps
    << " steps before), against the reference's static equilibrium: tip error relative to the "
       "reference tip deflection, and the elastic energy (corotated, element by element) over "
       "the reference's. \"auto\" is groups.count = \"auto\" (docs/SOLVER.md, \"Group count\"): "
       "the smallest count whose rotation spread at the equilibrium is within 0.1 rad. The "
       "slender beams are 1 x 0.05 x 0.05 m, 40 x 2 x 2 cells (800 tets), under their own "
       "weight.\n\n"
    << "| scene | groups | tip error | energy / reference | steps to rest |\n"
    << "|---|---|---|---|---|\n";
  for (const LargeDeflectionRow& r : large) {
    std::snprintf(
        line, sizeof line, "| %s | %s%d%s | %.4f | %.3f | %d%s |\n", r.scene.c_str(),
        r.automatic ? "auto: " : "", r.groups,
        r.automatic ? (" (spread " + Fixed(r.rotation_spread_rad, 3) + " rad)").c_str() : "",
        r.tip_error_rel, r.energy_ratio, r.steps, r.settled ? "" : " (not settled)");
    m << line;
  }
  m << "\n## Soft body: large strain\n\n"
    << "A half ellipsoid (semi-axes 0.1, 0.1, 0.15 m, 1,580 tets) on its clamped flat base under "
       "gravity, nu = 0.3, rho = 1000 kg/m^3 (solver/experiments/experiments.h, MakeSoftDome); "
       "METIS groups, the robust solver from rest brought to rest (within 3e-5 of the largest "
       "displacement), against the reference's static equilibrium: the largest node error over "
       "the largest displacement, and the rms node error over it. Both group rotation fits "
       "(docs/SOLVER.md, \"Group rotation\"); \"auto\" is the automatic count for that fit.\n\n"
    << "| E, Pa | largest displacement, m | rotation fit | groups | max node error / max "
       "displacement | rms node error / max displacement | steps to rest |\n"
       "|---|---|---|---|---|---|---|\n";
  for (const SoftBodyRow& r : soft) {
    std::snprintf(line, sizeof line, "| %.0f | %.4f | %s | %s%d | %.4f | %.4f | %d%s |\n",
                  r.youngs_modulus_pa, r.max_displacement_m, FitName(r.fit),
                  r.automatic ? "auto: " : "", r.groups, r.max_error_rel, r.rms_error_rel, r.steps,
                  r.settled ? "" : " (not settled)");
    m << line;
  }
  m << "\n## Static mode: the slender cantilever against the elastica\n\n"
    << "Beam 1 x 0.05 x 0.05 m clamped at x = 0 under its own weight, nu = 0.3, rho = 1000 "
       "kg/m^3, E set by the load parameter q L^3 / (E I) (q = rho g A); 5 tets per cell. The "
       "reference solver's static mode from rest under the full load (relative residual 1e-6), "
       "against the inextensible Euler elastica solved by shooting "
       "(solver/experiments/elastica.h). Linear tets lock in bending: the coarse meshes are "
       "stiff. Wall-clock seconds of one run on this machine.\n\n"
    << "| q L^3 / (E I) | cells | tets | converged | iterations | relative residual | seconds | "
       "tip deflection, m | elastica, m | ratio |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const StaticRow& r : statics) {
    std::snprintf(line, sizeof line,
                  "| %.1f | %d x %d x %d | %d | %s | %d | %.1e | %.2f | %.5f | %.5f | %.4f |\n",
                  r.load_parameter, r.cells[0], r.cells[1], r.cells[2],
                  5 * r.cells[0] * r.cells[1] * r.cells[2], r.run.report.converged ? "yes" : "no",
                  r.run.report.iterations, r.run.report.relative_residual, r.seconds,
                  r.run.tip_deflection_m, r.run.elastica_m, r.run.ratio());
    m << line;
  }
  return m.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path, markdown_path, configs_dir = "configs";
  CLI::App app{
      "hapfem-accuracy: the paper's experiments (Fig. 2, Fig. 3, the bind limitation) as numbers"};
  app.add_option("--json", json_path, "write JSON here instead of stdout");
  app.add_option("--markdown", markdown_path, "write the Markdown tables here");
  app.add_option("--configs", configs_dir, "folder of the shipped scenes")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    Results results;
    BodyState reference;
    const auto start = std::chrono::steady_clock::now();
    results.fig2 = RunFig2(results.beam, &reference);
    for (BindMode mode : {BindMode::kRobust, BindMode::kFaithful})
      results.fig3.push_back(RunFig3(results.cube, mode, 4));
    results.sweep = RunBindSweep(results.beam, 4);
    results.cost = RunBindCost(results.beam);
    results.scenes = RunSceneGaps(configs_dir);
    results.statics = RunStaticConvergence();
    results.large = RunLargeDeflection();
    results.soft = RunSoftBody();
    const std::string json = Json(results);
    if (json_path.empty()) {
      std::fputs(json.c_str(), stdout);
    } else {
      std::ofstream(json_path) << json;
    }
    if (!markdown_path.empty()) std::ofstream(markdown_path) << Markdown(results);
    std::fprintf(stderr, "hapfem-accuracy: done in %.1f s\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hapfem-accuracy: %s\n", e.what());
    return 1;
  }
}
