#pragma once
// Step-time ratios between group counts that a slow minute of a shared machine cannot skew:
// the solvers of one mesh are stepped in turns, a block of steps each, so that every solver
// sees the same minutes (docs/PERFORMANCE.md, "Many groups").

#include <vector>

#include "solver/fem_model.h"
#include "solver/grouped_solver.h"

namespace hapfem::bench {

struct InterleavedRow {
  int groups = 0;
  double median_ms = 0, p99_ms = 0;
  double bind_iterations_mean = 0;
  double ratio_to_first = 0;  // median / the first group count's median
};

/// Builds one robust solver per group count (settings otherwise as given), runs warmup_steps
/// of each, then `rounds` rounds of `block` timed steps of each in turn (after a few untimed
/// ones).
std::vector<InterleavedRow> MeasureInterleaved(const FemModel& model,
                                               const GroupedSolverSettings& settings,
                                               const std::vector<int>& group_counts,
                                               int warmup_steps, int rounds, int block);

}  // namespace hapfem::bench
