#include "bench/perf/interleaved.h"

#include <chrono>
#include <memory>

#include "clients/statistics.h"
#include "solver/body_state.h"

namespace hapfem::bench {
namespace {

constexpr int kRewarmSteps = 10;

}  // namespace

std::vector<InterleavedRow> MeasureInterleaved(const FemModel& model,
                                               const GroupedSolverSettings& settings,
                                               const std::vector<int>& group_counts,
                                               int warmup_steps, int rounds, int block) {
  std::vector<std::unique_ptr<GroupedSolver>> solvers;
  std::vector<BodyState> states;
  for (int groups : group_counts) {
    GroupedSolverSettings s = settings;
    s.bind_mode = BindMode::kRobust;
    s.partition.groups = groups;
    solvers.push_back(std::make_unique<GroupedSolver>(&model, s));
    states.push_back(RestState(model));
    for (int i = 0; i < warmup_steps; ++i) solvers.back()->Step(&states.back());
  }
  std::vector<std::vector<double>> ms(solvers.size());
  std::vector<long> iterations(solvers.size(), 0);
  for (int round = 0; round < rounds; ++round) {
    for (size_t i = 0; i < solvers.size(); ++i) {
      // The first steps after a switch reload the solver's factors into the caches, which a
      // solver stepping alone (the daemon) does not: they are run, not timed.
      for (int step = 0; step < kRewarmSteps; ++step) solvers[i]->Step(&states[i]);
      for (int step = 0; step < block; ++step) {
        const auto start = std::chrono::steady_clock::now();
        iterations[i] += solvers[i]->Step(&states[i]).bind_iterations;
        ms[i].push_back(
            1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      }
    }
  }
  std::vector<InterleavedRow> rows;
  for (size_t i = 0; i < solvers.size(); ++i) {
    InterleavedRow row;
    row.groups = group_counts[i];
    row.median_ms = client::Percentile(&ms[i], 0.5);
    row.p99_ms = client::Percentile(&ms[i], 0.99);
    row.bind_iterations_mean = static_cast<double>(iterations[i]) / ms[i].size();
    row.ratio_to_first = row.median_ms / (rows.empty() ? row.median_ms : rows.front().median_ms);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace hapfem::bench
