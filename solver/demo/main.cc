// hapfem-sim: loads a scene, steps it with the reference solver (or solves the static
// equilibrium), prints tip displacement and energy, and writes VTK frames.
//
//   hapfem-sim configs/beam.toml --steps 2000 --print-every 100 --vtk-dir out --vtk-every 100
//   hapfem-sim configs/beam.toml --static

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "solver/energy.h"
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

// The tip is the set of nodes on the mesh's +x face (where a beam fixed at x = min is free).
std::vector<int> TipNodes(const hapfem::TetMesh& mesh) {
  const Vec3 lo = mesh.bounds_min(), hi = mesh.bounds_max();
  const double slack = 1e-9 * (hi - lo).norm();
  hapfem::AxisAlignedBox face{Vec3(hi.x() - slack, lo.y() - slack, lo.z() - slack),
                              hi + Vec3::Constant(slack)};
  return hapfem::NodesInBox(mesh, face);
}

Vec3 MeanDisplacement(const hapfem::FemModel& model, const BodyState& state,
                      const std::vector<int>& nodes) {
  Vec3 sum = Vec3::Zero();
  for (int i : nodes) {
    sum += hapfem::NodeOf(state.positions_m, i) - hapfem::NodeOf(model.rest_positions_m(), i);
  }
  return sum / static_cast<double>(nodes.size());
}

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
  const Vec3 d = MeanDisplacement(model, state, tip);
  const double kinetic = hapfem::KineticEnergy(model, state.velocities_m_per_s);
  const double elastic = hapfem::ElasticEnergy(model, formulation, state.positions_m);
  const double load = hapfem::LoadPotential(model, state.positions_m);
  std::printf(
      "%-10s tip_m=(% .6e, % .6e, % .6e)  E_kin=%.6e J  E_el=%.6e J  E_load=% .6e J  E=% .6e J\n",
      label, d.x(), d.y(), d.z(), kinetic, elastic, load, kinetic + elastic + load);
}

int Run(const Options& options) {
  hapfem::io::Scene scene = hapfem::io::LoadScene(options.scene);
  for (const std::string& w : scene.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  const hapfem::FemModel& model = *scene.model;
  const hapfem::ReferenceSolverSettings& settings = scene.config.reference;
  const std::vector<int> tip = TipNodes(model.mesh());
  std::printf(
      "scene %s: %d nodes, %d tets, %zu surface triangles, %.6g kg, %zu fixed nodes, "
      "%zu tip nodes, dt %.6g s, %s\n",
      options.scene.c_str(), model.num_nodes(), model.mesh().num_tets(),
      model.mesh().surface().size(), model.total_mass_kg(), model.boundary().fixed_nodes.size(),
      tip.size(), settings.timestep_s,
      settings.formulation == hapfem::Formulation::kCorotated ? "corotated" : "linear");

  hapfem::ReferenceSolver solver(&model, settings);
  BodyState state = hapfem::RestState(model);

  if (options.solve_static) {
    const auto start = std::chrono::steady_clock::now();
    const hapfem::StaticReport r = solver.SolveStatic(&state);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("static: %s after %d iterations, relative residual %.3e, %.3f s\n",
                r.converged ? "converged" : "NOT converged", r.iterations, r.relative_residual,
                seconds);
    PrintState("static", model, settings.formulation, state, tip);
    WriteFrame(options, model, state, 0);
    return r.converged ? 0 : 2;
  }

  int not_converged = 0, max_pcg = 0;
  double step_seconds = 0.0;
  PrintState("step 0", model, settings.formulation, state, tip);
  WriteFrame(options, model, state, 0);
  for (int step = 1; step <= options.steps; ++step) {
    const auto start = std::chrono::steady_clock::now();
    const hapfem::StepReport r = solver.Step(&state);
    step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r.outcome == hapfem::StepOutcome::kNonFinite) {
      std::fprintf(stderr, "step %d: non-finite state, stopping\n", step);
      return 3;
    }
    not_converged += r.outcome == hapfem::StepOutcome::kNotConverged;
    max_pcg = std::max(max_pcg, r.pcg.iterations);
    if (options.print_every > 0 && (step % options.print_every == 0 || step == options.steps)) {
      const std::string label = "step " + std::to_string(step);
      PrintState(label.c_str(), model, settings.formulation, state, tip);
    }
    if (options.vtk_every > 0 && step % options.vtk_every == 0)
      WriteFrame(options, model, state, step);
  }
  if (options.vtk_every == 0) WriteFrame(options, model, state, options.steps);
  std::printf(
      "%d steps: mean %.3f ms/step (wall clock, this machine), max PCG iterations %d, "
      "%d steps hit the PCG cap\n",
      options.steps, 1e3 * step_seconds / std::max(options.steps, 1), max_pcg, not_converged);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{"hapfem-sim: step a scene with the reference corotated FEM solver"};
  app.add_option("scene", options.scene, "scene file (TOML)")->capture_default_str();
  app.add_option("--steps", options.steps, "time steps to run")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--print-every", options.print_every, "print the state every N steps (0: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--static", options.solve_static,
               "solve the static equilibrium instead of stepping");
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
