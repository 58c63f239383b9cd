#include "solver/group_count.h"

#include <algorithm>
#include <chrono>

#include "solver/validation.h"

namespace hapfem {

std::vector<int> GroupCountCandidates(int num_tets, int min_tets_per_group) {
  std::vector<int> counts;
  for (int g : {2, 3, 4, 6, 8, 12, 16})
    if (g * min_tets_per_group <= num_tets) counts.push_back(g);
  return counts;
}

GroupCountChoice ChooseGroupCount(const FemModel& model, const GroupedSolverSettings& settings,
                                  int trial_steps) {
  constexpr int kWarmupSteps = 10;
  using Clock = std::chrono::steady_clock;
  GroupCountChoice choice;
  double best_ms = 0.0;
  for (int groups : GroupCountCandidates(model.mesh().num_tets())) {
    GroupedSolverSettings s = settings;
    s.partition.groups = groups;
    std::unique_ptr<GroupedSolver> solver;
    try {
      solver = std::make_unique<GroupedSolver>(&model, s);
    } catch (const ValidationError&) {
      continue;  // this count cannot be partitioned (e.g. more slabs than cells)
    }
    BodyState state = RestState(model);
    for (int i = 0; i < kWarmupSteps; ++i) solver->Step(&state);
    std::vector<double> ms;
    for (int i = 0; i < trial_steps; ++i) {
      const auto start = Clock::now();
      solver->Step(&state);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
    std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
    const double median = ms[ms.size() / 2];
    choice.trials.push_back({groups, median});
    if (choice.groups == 0 || median < best_ms) {
      choice.groups = groups;
      best_ms = median;
    }
  }
  if (choice.groups == 0) {
    throw ValidationError("groups.count",
                          "groups.count = \"auto\": no count of 2 or more groups can partition "
                          "this mesh (it needs at least 200 tets); set a count");
  }
  return choice;
}

}  // namespace hapfem
