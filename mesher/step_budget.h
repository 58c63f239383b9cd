#pragma once
// hapfem-mesh --budget-ms (docs/MESHING.md, "A step budget"): the largest tet count of a
// surface whose grouped-solver step holds a time on this machine, found by meshing at doubling
// counts and timing a short run of each, then once between the last that held and the first
// that did not. A measurement of this machine at this load: the choice is printed with the
// figures it rests on, never used by a test as a number.

#include <functional>

#include "mesher/mesh_surface.h"

namespace hapfem::mesher {

struct StepBudget {
  double budget_ms = 1.0;  // the step's p99 must not exceed it, ms
  int first_tets = 1000;   // the first count tried; doubled from there
  int max_tets = 200'000;  // the largest count tried
  int groups = 8;          // METIS groups of the grouped solver timed (a shipped scene's)
  int steps = 300;         // steps timed per count, after 50 not timed
};

struct BudgetTrial {
  int target_tets = 0;
  int tets = 0;  // what the meshing gave (within 10 % of the target)
  double median_ms = 0, p99_ms = 0;
  bool holds = false;
};

struct BudgetChoice {
  std::vector<BudgetTrial> trials;  // in the order run
  int chosen = -1;                  // index into trials of the largest that held; -1: none did
  MeshedSurface mesh;               // the chosen trial's mesh
};

/// Not realtime (each trial meshes, factors and runs 350 steps). The body is timed as a soft
/// solid (10 kPa, Poisson 0.45, 1000 kg/m^3) sagging under gravity from its lowest tenth.
/// @param report called after each trial (for progress). @throws io::InputError as MeshSurface.
BudgetChoice ChooseTetsForBudget(const SurfaceSource& source, const StepBudget& budget,
                                 const std::function<void(const BudgetTrial&)>& report);

}  // namespace hapfem::mesher
