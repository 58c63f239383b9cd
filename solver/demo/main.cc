// hapfem-sim: loads a scene, steps it with the scene's solver (grouped or reference), or solves
// the static equilibrium with the reference solver; prints tip displacement and energy, and
// writes VTK frames.
//
//   hapfem-sim configs/beam.toml --steps 2000 --print-every 100 --vtk-dir out --vtk-every 100
//   hapfem-sim configs/beam.toml --static

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "solver/energy.h"
#include "solver/experiments/experiments.h"
#include "solver/io/input_error.h"
#include "solver/io/scene.h"
#include "solver/io/vtu_writer.h"
#include "solver/reference_solver.h"

namespace {

using hapfem::BodyState;
using hapfem::Vec3;

struct Options {
  std::string scene = "configs/beam.toml";
  int steps = 1000;
  int print_every = 100;
  bool solve_static = false;
  std::string vtk_dir;
  int vtk_every = 0;  // 0: only the final state
};

void WriteFrame(const Options& options, const hapfem::FemModel& model, const BodyState& state,
                int frame) {
  if (options.vtk_dir.empty()) return;
  std::filesystem::create_directories(options.vtk_dir);
  const Eigen::VectorXd displacement = state.positions_m - model.rest_positions_m();
  char name[64];
  std::snprintf(name, sizeof name, "frame_%06d.vtu", frame);
  hapfem::io::WriteVtu(
      std::filesystem::path(options.vtk_dir) / name, model.mesh(), state.positions_m,
      {{"displacement_m", &displacement}, {"velocity_m_per_s", &state.velocities_m_per_s}});
}

void PrintState(const char* label, const hapfem::FemModel& model, hapfem::Formulation formulation,
                const BodyState& state, const std::vector<int>& tip) {
  const Vec3 d = hapfem::experiments::MeanDisplacement(model, state, tip);
  const double kinetic = hapfem::KineticEnergy(model, state.velocities_m_per_s);
  const double elastic = hapfem::ElasticEnergy(model, formulation, state.positions_m);
  const double load = hapfem::LoadPotential(model, state.positions_m);
  std::printf(
      "%-10s tip_m=(% .6e, % .6e, % .6e)  E_kin=%.6e J  E_el=%.6e J  E_load=% .6e J  E=% .6e J\n",
      label, d.x(), d.y(), d.z(), kinetic, elastic, load, kinetic + elastic + load);
}

// What one step reports, whichever solver ran it.
struct StepInfo {
  bool fatal = false;    // the run cannot go on
  bool counted = false;  // a step to count: PCG cap hit (reference) or a reset (grouped)
  int iterations = 0;    // PCG (reference) or bind (grouped) iterations
  double gap_m = 0.0;    // grouped: largest distance between copies of a shared node
};

void PrintGroupedSetup(const hapfem::GroupedSolver& solver) {
  const hapfem::GroupedSolverSettings& s = solver.settings();
  std::printf("grouped solver: %d groups (%s), %s bind, %s-precision factors, %d thread(s)%s\n%s",
              solver.num_groups(),
              s.partition.method == hapfem::PartitionMethod::kSlabs ? "slabs" : "METIS",
              s.bind_mode == hapfem::BindMode::kRobust ? "robust" : "faithful",
              s.factor_precision == hapfem::FactorPrecision::kSingle ? "single" : "double",
              s.threads, solver.threads_pinned() ? " (workers pinned)" : "",
              hapfem::DescribeGroups(solver.group_summary()).c_str());
  int64_t factor_entries = 0;
  for (int g = 0; g < solver.num_groups(); ++g) {
    if (solver.group(g).factor()) factor_entries += solver.group(g).factor()->factor_nonzeros();
  }
  std::printf("factors: %lld entries in all (streamed twice a step)\n",
              static_cast<long long>(factor_entries));
  const hapfem::BindBounds& b = solver.bind_bounds();
  if (b.sufficient_n_per_m > 0) {
    std::printf(
        "bind coefficient bound: k < %.6g N/m at any rotation (sufficient), k < %.6g N/m at rest "
        "(sharp)\n",
        b.sufficient_n_per_m, b.sharp_at_rest_n_per_m);
  }
  if (s.bind_mode == hapfem::BindMode::kFaithful &&
      s.bind_coefficient_n_per_m > b.sufficient_n_per_m) {
    std::fprintf(stderr,
                 "warning: grouped_solver.bind_coefficient_n_per_m = %.6g exceeds the stability "
                 "bound %.6g N/m: "
                 "the faithful bind iteration may diverge (robust mode has no such limit)\n",
                 s.bind_coefficient_n_per_m, b.sufficient_n_per_m);
  }
}

int RunStatic(const Options& options, const hapfem::io::Scene& scene, const std::vector<int>& tip) {
  const hapfem::FemModel& model = *scene.model;
  std::unique_ptr<hapfem::ReferenceSolver> solver = hapfem::io::MakeReferenceSolver(scene);
  BodyState state = hapfem::RestState(model);
  const auto start = std::chrono::steady_clock::now();
  const hapfem::StaticReport r = solver->SolveStatic(&state);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("static (reference solver): %s after %d iterations, relative residual %.3e, %.3f s\n",
              r.converged ? "converged" : "NOT converged", r.iterations, r.relative_residual,
              seconds);
  PrintState("static", model, scene.config.reference.formulation, state, tip);
  WriteFrame(options, model, state, 0);
  return r.converged ? 0 : 2;
}

int Run(const Options& options) {
  hapfem::io::Scene scene = hapfem::io::LoadScene(options.scene);
  for (const std::string& w : scene.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  for (const std::string& n : scene.notes) std::printf("%s\n", n.c_str());
  const hapfem::FemModel& model = *scene.model;
  const bool grouped = scene.config.method == hapfem::io::SolverMethod::kGrouped;
  const std::vector<int> tip = hapfem::experiments::TipNodes(model.mesh());
  std::printf(
      "scene %s: %d nodes, %d tets, %zu surface triangles, %.6g kg, %zu fixed nodes, "
      "%zu tip nodes, dt %.6g s, %s solver\n",
      options.scene.c_str(), model.num_nodes(), model.mesh().num_tets(),
      model.mesh().surface().size(), model.total_mass_kg(), model.boundary().fixed_nodes.size(),
      tip.size(), scene.config.reference.timestep_s, grouped ? "grouped" : "reference");
  if (options.solve_static) return RunStatic(options, scene, tip);

  // Energies are reported with the per-element corotated measure for both solvers.
  const hapfem::Formulation measure =
      grouped ? hapfem::Formulation::kCorotated : scene.config.reference.formulation;
  std::function<StepInfo(BodyState*)> step;
  std::unique_ptr<hapfem::GroupedSolver> grouped_solver;
  std::unique_ptr<hapfem::ReferenceSolver> reference_solver;
  if (grouped) {
    hapfem::GroupCountChoice choice;
    grouped_solver = hapfem::io::MakeGroupedSolver(scene, &choice);
    if (!choice.candidates.empty()) {
      std::printf("%s; spread per count:", hapfem::DescribeGroupCountChoice(
                                               choice, scene.config.group_rotation_tolerance_rad)
                                               .c_str());
      for (const hapfem::GroupCountCandidate& c : choice.candidates)
        std::printf(" %d: %.3f rad", c.groups, c.rotation_spread_rad);
      std::printf("\n");
    }
    PrintGroupedSetup(*grouped_solver);
    step = [&](BodyState* s) {
      const hapfem::GroupedStepReport r = grouped_solver->Step(s);
      return StepInfo{false, r.outcome == hapfem::GroupedOutcome::kReset, r.bind_iterations,
                      r.gap_m};
    };
  } else {
    reference_solver = hapfem::io::MakeReferenceSolver(scene);
    step = [&](BodyState* s) {
      const hapfem::StepReport r = reference_solver->Step(s);
      return StepInfo{r.outcome == hapfem::StepOutcome::kNonFinite,
                      r.outcome == hapfem::StepOutcome::kNotConverged, r.pcg.iterations, 0.0};
    };
  }

  BodyState state = hapfem::RestState(model);
  int counted = 0, max_iterations = 0;
  double step_seconds = 0.0, max_gap = 0.0;
  PrintState("step 0", model, measure, state, tip);
  WriteFrame(options, model, state, 0);
  for (int i = 1; i <= options.steps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const StepInfo info = step(&state);
    step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (info.fatal) {
      std::fprintf(stderr, "step %d: non-finite state, stopping\n", i);
      return 3;
    }
    counted += info.counted;
    max_iterations = std::max(max_iterations, info.iterations);
    max_gap = std::max(max_gap, info.gap_m);
    if (options.print_every > 0 && (i % options.print_every == 0 || i == options.steps)) {
      const std::string label = "step " + std::to_string(i);
      PrintState(label.c_str(), model, measure, state, tip);
    }
    if (options.vtk_every > 0 && i % options.vtk_every == 0) WriteFrame(options, model, state, i);
  }
  if (options.vtk_every == 0) WriteFrame(options, model, state, options.steps);
  const double mean_ms = 1e3 * step_seconds / std::max(options.steps, 1);
  if (grouped) {
    const double size = grouped_solver->object_size_m();
    std::printf(
        "%d steps: mean %.3f ms/step (wall clock, this machine), max %d bind iterations, "
        "max gap %.3e m (%.3e of the object size), %d resets\n",
        options.steps, mean_ms, max_iterations, max_gap, max_gap / size, counted);
  } else {
    std::printf(
        "%d steps: mean %.3f ms/step (wall clock, this machine), max PCG iterations %d, "
        "%d steps hit the PCG cap\n",
        options.steps, mean_ms, max_iterations, counted);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{"hapfem-sim: step a scene with the grouped or the reference corotated FEM solver"};
  app.add_option("scene", options.scene, "scene file (TOML)")->capture_default_str();
  app.add_option("--steps", options.steps, "time steps to run")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--print-every", options.print_every, "print the state every N steps (0: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--static", options.solve_static,
               "solve the static equilibrium (reference solver) instead of stepping");
  app.add_option("--vtk-dir", options.vtk_dir, "write .vtu frames into this folder");
  app.add_option("--vtk-every", options.vtk_every, "write a frame every N steps (0: final only)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hapfem-sim: %s\n", e.what());
    return 1;
  }
}
