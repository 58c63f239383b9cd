#include "solver/group_count.h"

#include <cstdio>

#include "solver/reference_solver.h"
#include "solver/rotation_spread.h"
#include "solver/validation.h"

namespace hapfem {

std::vector<int> GroupCountCandidates(int num_tets, int min_tets_per_group) {
  std::vector<int> counts;
  for (int g : {2, 4, 6, 8, 12, 16, 24, 32})
    if (g * min_tets_per_group <= num_tets) counts.push_back(g);
  return counts;
}

std::string DescribeGroupCountChoice(const GroupCountChoice& choice, double tolerance_rad) {
  char line[256];
  const double spread =
      choice.candidates.empty() ? 0.0 : choice.candidates.back().rotation_spread_rad;
  std::snprintf(line, sizeof line,
                "groups.count = \"auto\": %d groups, rotation spread %.3g rad at the %s (tolerance "
                "%.3g rad%s)",
                choice.groups, spread,
                choice.equilibrium_converged ? "equilibrium" : "best unconverged static shape",
                tolerance_rad,
                choice.within_tolerance ? "" : "; no candidate met it, the largest was taken");
  return line;
}

GroupCountChoice ChooseGroupCount(const FemModel& model, const PartitionSettings& partition,
                                  RotationFit rotation_fit, double tolerance_rad) {
  GroupCountChoice choice;
  BodyState equilibrium = RestState(model);
  if (model.has_fixed_nodes()) {
    choice.equilibrium_converged = ReferenceSolver(&model, {}).SolveStatic(&equilibrium).converged;
  }
  for (int groups : GroupCountCandidates(model.mesh().num_tets())) {
    PartitionSettings settings = partition;
    settings.groups = groups;
    std::vector<int> group_of_tet;
    try {
      group_of_tet = PartitionTets(model.mesh(), settings);
    } catch (const ValidationError&) {
      continue;  // this count cannot be partitioned (e.g. more slabs than cells)
    }
    const double spread = MaxRotationSpread(
        model, group_of_tet,
        FittedGroupRotations(model, group_of_tet, groups, rotation_fit, equilibrium.positions_m),
        equilibrium.positions_m);
    choice.candidates.push_back({groups, spread});
    choice.groups = groups;
    if (spread <= tolerance_rad) {
      choice.within_tolerance = true;
      break;
    }
  }
  if (choice.groups == 0) {
    throw ValidationError("groups.count",
                          "groups.count = \"auto\": no count of 2 or more groups can partition "
                          "this mesh (it needs at least 40 tets); set a count");
  }
  return choice;
}

}  // namespace hapfem
