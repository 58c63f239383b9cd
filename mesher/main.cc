// hapfem-mesh: a closed surface (STL, OBJ, PLY) checked and filled with tetrahedra, written as
// Gmsh 4.1 for a scene's mesh.file (docs/MESHING.md).
//   hapfem-mesh organ.stl -o organ.msh --tets 5000
//   hapfem-mesh scan.ply -o scan.msh --length-unit-m 0.001 --edge-m 0.004
//   hapfem-mesh liver.obj --region tumour.obj -o liver.msh --tets 8000   # physical groups 1, 2
//   hapfem-mesh organ.stl -o organ.msh --budget-ms 0.9   # the most tets whose step holds 0.9 ms
// Exit status: 0 written, 2 a bad surface, flag or file (one line on stderr says what, where
// and what to do).

#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mesher/mesh_surface.h"
#include "mesher/step_budget.h"

namespace {

using namespace hapfem::mesher;

struct Options {
  SurfaceSource source;
  std::filesystem::path output;
  std::optional<StepBudget> budget;  // --budget-ms
};

// --budget-ms: the trials as they run, then the choice; nothing when no count held.
std::optional<MeshedSurface> MeshForBudget(const Options& o) {
  const StepBudget& b = *o.budget;
  std::printf(
      "timing the grouped solver's step (%d METIS groups, %d steps) for a p99 within "
      "%.4g ms:\n",
      b.groups, b.steps, b.budget_ms);
  BudgetChoice choice = ChooseTetsForBudget(o.source, b, [&](const BudgetTrial& t) {
    std::printf("  %7d tets: step median %.3f ms, p99 %.3f ms: %s\n", t.tets, t.median_ms, t.p99_ms,
                t.holds ? "holds" : "over");
    std::fflush(stdout);
  });
  if (choice.chosen < 0) {
    const BudgetTrial& first = choice.trials.front();
    std::fprintf(stderr,
                 "hapfem-mesh: even %d tets take a step of %.3f ms (p99), over --budget-ms %.4g: "
                 "give a larger budget, or fewer groups (--budget-groups)\n",
                 first.tets, first.p99_ms, b.budget_ms);
    return std::nullopt;
  }
  const BudgetTrial& t = choice.trials[choice.chosen];
  std::printf("chose %d tets (p99 %.3f ms within %.4g ms, on this machine now)\n", t.tets, t.p99_ms,
              b.budget_ms);
  return std::move(choice.mesh);
}

int Run(const Options& o) {
  std::optional<MeshedSurface> meshed = o.budget ? MeshForBudget(o) : MeshSurface(o.source);
  if (!meshed) return 2;
  const MeshedSurface& m = *meshed;
  const std::string source = o.source.surface.string();
  std::printf("%s: %d triangles, %d vertices, %d shell%s, %.6g m^3 enclosed, %.6g m^2\n",
              source.c_str(), m.body.triangles, m.body.vertices, m.body.shells,
              m.body.shells == 1 ? "" : "s", m.body.volume_m3, m.body.area_m2);
  for (size_t r = 0; r < m.region_tets.size(); ++r) {
    std::printf("%s: physical group %zu, %d tets\n", o.source.regions[r].c_str(), r + 2,
                m.region_tets[r]);
  }
  WriteGmsh41(m.mesh, o.output);
  if (m.mesh.edge_m > 0) {
    std::printf("%s: %zu tets, %zu nodes at edge %.4g m (%d meshing%s)\n", o.output.c_str(),
                m.mesh.tets.size(), m.mesh.positions_m.size(), m.mesh.edge_m, m.mesh.meshings,
                m.mesh.meshings == 1 ? "" : "s");
  } else {
    std::printf("%s: %zu tets, %zu nodes, the surface's triangles kept\n", o.output.c_str(),
                m.mesh.tets.size(), m.mesh.positions_m.size());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"hapfem-mesh: a closed surface (STL, OBJ, PLY) filled with tetrahedra (Gmsh 4.1)"};
  app.add_option("surface", o.source.surface, "closed triangle surface: .stl, .obj or .ply")
      ->required();
  app.add_option("-o,--output", o.output, "tetrahedral mesh to write (.msh, Gmsh 4.1)")->required();
  app.add_option("--length-unit-m", o.source.length_unit_m,
                 "metres per unit of the surface file (0.001 for millimetres)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  auto* edge = app.add_option("--edge-m", o.source.sizing.edge_m,
                              "target edge length, m: the surface is remeshed to it")
                   ->check(CLI::PositiveNumber);
  auto* tets = app.add_option("--tets", o.source.sizing.tets,
                              "target number of tets (within 10 %): the edge length is found")
                   ->check(CLI::Range(1, kMaxTets));
  edge->excludes(tets);
  StepBudget budget;
  auto* budget_ms = app.add_option("--budget-ms", budget.budget_ms,
                                   "the most tets whose solver step (p99) holds this, ms, "
                                   "measured here: meshes and times doubling counts")
                        ->check(CLI::PositiveNumber);
  budget_ms->excludes(edge)->excludes(tets);
  app.add_option("--budget-max-tets", budget.max_tets, "the largest count --budget-ms tries")
      ->capture_default_str()
      ->check(CLI::Range(1000, kMaxTets));
  app.add_option("--budget-groups", budget.groups, "METIS groups of the solver --budget-ms times")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app.add_option("--region", o.source.regions,
                 "closed surface inside the body whose tets become physical group 2, 3, ... "
                 "(repeatable; the body is group 1)");
  app.add_flag("--flip-normals", o.source.flip_normals,
               "reverse every triangle first (for a surface whose normals point inward)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (*budget_ms) o.budget = budget;
  try {
    return Run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hapfem-mesh: %s\n", e.what());
    return 2;
  }
}
