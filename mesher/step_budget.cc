#include "mesher/step_budget.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "solver/body_state.h"
#include "solver/fem_model.h"
#include "solver/grouped_solver.h"

namespace hapfem::mesher {
namespace {

// The grouped solver's step on `mesh`, median and p99 over budget.steps steps, ms.
std::pair<double, double> TimeSteps(const TetrahedralMesh& mesh, const StepBudget& budget) {
  TetMesh tets = TetMesh::Build(mesh.positions_m, mesh.tets);
  BoundaryConditions boundary;
  boundary.gravity_m_per_s2 = Vec3(0, 0, -9.81);
  const double lowest_m = tets.bounds_min().z() + 0.1 * (tets.bounds_max() - tets.bounds_min()).z();
  boundary.fixed_nodes = NodesWhere(tets, [&](const Vec3& p) { return p.z() <= lowest_m; });
  Material tissue;
  tissue.youngs_modulus_pa = 1e4;
  tissue.poisson_ratio = 0.45;
  tissue.density_kg_per_m3 = 1000;
  RayleighDamping damping;
  damping.alpha_per_s = 4.0;
  const FemModel model(std::move(tets), tissue, damping, boundary);
  GroupedSolverSettings settings;
  settings.partition.method = PartitionMethod::kMetis;
  settings.partition.groups = std::min(budget.groups, model.mesh().num_tets());
  GroupedSolver solver(&model, settings);
  BodyState state = RestState(model);
  std::vector<double> ms;
  for (int i = 0; i < 50 + budget.steps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    solver.Step(&state);
    const double step_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (i >= 50) ms.push_back(step_ms);
  }
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms[static_cast<size_t>(0.99 * (ms.size() - 1))]};
}

}  // namespace

BudgetChoice ChooseTetsForBudget(const SurfaceSource& source, const StepBudget& budget,
                                 const std::function<void(const BudgetTrial&)>& report) {
  BudgetChoice choice;
  const auto trial = [&](int target) {
    SurfaceSource s = source;
    s.sizing = {};
    s.sizing.tets = target;
    MeshedSurface meshed = MeshSurface(s);
    BudgetTrial t;
    t.target_tets = target;
    t.tets = static_cast<int>(meshed.mesh.tets.size());
    std::tie(t.median_ms, t.p99_ms) = TimeSteps(meshed.mesh, budget);
    t.holds = t.p99_ms <= budget.budget_ms;
    choice.trials.push_back(t);
    if (t.holds && (choice.chosen < 0 || t.tets > choice.trials[choice.chosen].tets)) {
      choice.chosen = static_cast<int>(choice.trials.size()) - 1;
      choice.mesh = std::move(meshed);
    }
    report(t);
    return t.holds;
  };
  int held = 0, failed = 0;
  for (int target = std::min(budget.first_tets, budget.max_tets);;
       target = std::min(2 * target, budget.max_tets)) {
    if (!trial(target)) {
      failed = target;
      break;
    }
    held = target;
    if (target == budget.max_tets) break;
  }
  // Once between the last count that held and the first that did not (geometric middle).
  if (held > 0 && failed > 0) trial(static_cast<int>(std::lround(std::sqrt(1.0 * held * failed))));
  return choice;
}

}  // namespace hapfem::mesher
