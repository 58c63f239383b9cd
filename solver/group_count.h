#pragma once
// The group count by measurement: the "auto" setting of groups.count. Every candidate count
// is built and stepped from rest for a short run on this machine; the fastest median step wins.
// One group is not a candidate: one rotation for the whole body does not bend (docs/SOLVER.md).

#include <vector>

#include "solver/grouped_solver.h"

namespace hapfem {

struct GroupCountTrial {
  int groups = 0;
  double step_ms_median = 0.0;  // of the trial steps, wall clock
};

struct GroupCountChoice {
  int groups = 0;
  std::vector<GroupCountTrial> trials;  // every candidate that could be partitioned
};

/// Candidate counts 2, 3, 4, 6, 8, 12, 16 with at least `min_tets_per_group` tets per group.
std::vector<int> GroupCountCandidates(int num_tets, int min_tets_per_group = 100);

/// Times `trial_steps` steps (after 10 of warm-up) of each candidate with the other settings
/// as given and returns the fastest. Load time: builds one solver per candidate.
/// @throws ValidationError ("groups.count") if no candidate can be partitioned.
GroupCountChoice ChooseGroupCount(const FemModel& model, const GroupedSolverSettings& settings,
                                  int trial_steps = 40);

}  // namespace hapfem
