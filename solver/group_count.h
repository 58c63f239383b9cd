#pragma once
// The group count by accuracy: the "auto" setting of groups.count (docs/SOLVER.md, "Group
// count"). The body's equilibrium under its own loads is found by the reference solver's static
// mode; every candidate count is partitioned as configured and its rotation spread at that shape
// measured (rotation_spread.h): the largest angle between an element's rotation and its group's.
// The smallest count within the tolerance wins, else the largest candidate. The choice depends on
// the scene alone: the same scene gives the same groups on every machine, under any load.
//
// One group is not a candidate: one rotation for the whole body does not bend, and a body
// without loads (spread 0 at rest) gets 2 groups; what a probe does to it later is what the live
// indicator (GroupedSolver::rotation_spread_rad) reports.

#include <string>
#include <vector>

#include "solver/fem_model.h"
#include "solver/group_system.h"
#include "solver/partition.h"

namespace hapfem {

/// 0.1 rad (5.7 degrees): an element turned that far against its group's frame carries a false
/// stretch of about theta^2 / 2 = 0.5 %. On the beams of docs/ACCURACY.md the counts it picks are
/// within 0.35 % tip error of the reference (the measurement in "Group count by accuracy").
inline constexpr double kDefaultRotationToleranceRad = 0.1;

struct GroupCountCandidate {
  int groups = 0;
  double rotation_spread_rad = 0.0;  // at the equilibrium under the loads
};

struct GroupCountChoice {
  int groups = 0;
  bool within_tolerance = false;       // false: no candidate met it, the largest was taken
  bool equilibrium_converged = false;  // of the static solve (false: its best shape was used)
  std::vector<GroupCountCandidate> candidates;  // measured, ascending, up to the chosen one
};

/// Candidate counts 2, 4, 6, 8, 12, 16, 24, 32 with at least `min_tets_per_group` tets per
/// group (20: a slab of the slender beams here is then one cell of 2 x 2 across, and the
/// 800-tet cantilever at qL^3/EI = 10 needs 16 groups). Odd counts are left out: 3 slabs on the
/// 1 m cantilever at qL^3/EI = 2 had a smaller spread than 2 but no smaller error (1.00 %
/// against 0.98 %).
std::vector<int> GroupCountCandidates(int num_tets, int min_tets_per_group = 20);

/// "groups.count = \"auto\": 8 groups, rotation spread 0.047 rad at the equilibrium (tolerance
/// 0.1 rad)", or why no count met the tolerance, for logs.
std::string DescribeGroupCountChoice(const GroupCountChoice& choice, double tolerance_rad);

/// Load time (a static solve and one partition per candidate). `partition.groups` is ignored.
/// @throws ValidationError ("groups.count") if no candidate can be partitioned.
GroupCountChoice ChooseGroupCount(const FemModel& model, const PartitionSettings& partition,
                                  RotationFit rotation_fit,
                                  double tolerance_rad = kDefaultRotationToleranceRad);

}  // namespace hapfem
