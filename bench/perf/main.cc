// hapfem-bench: step time of the grouped solver against mesh size, group count, bind mode and
// threads (the paper's Fig. 1 and more), the per-element corotated reference on the same
// meshes, and the floor: one bare substitution over the same groups, timed in the same run.
// Prints a table, writes JSON (--json FILE); docs/PERFORMANCE.md explains the figures.
//
//   build/release/bench/perf/hapfem-bench --json bench.json      # full sweep (tens of minutes)
//   build/release/bench/perf/hapfem-bench --quick                # < 2 minutes
//   build/release/bench/perf/hapfem-bench --interleaved 6 8 10 --groups 2 4 8 16
//                                        # step ratios between group counts, in turns

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/perf/interleaved.h"
#include "clients/statistics.h"
#include "solver/experiments/experiments.h"
#include "solver/group_count.h"
#include "solver/grouped_solver.h"
#include "solver/reference_solver.h"

namespace {

using namespace hapfem;
using Clock = std::chrono::steady_clock;

constexpr double kBudgetMs = 0.9;  // p99 step that holds 1 kHz with room for the rest of a tick

struct Options {
  bool quick = false;
  int steps = 1000;  // measured steps per grouped row (after warm-up)
  int warmup = 50;
  int reference_steps = 30;   // the reference is slow: fewer steps
  double row_seconds = 30.0;  // cap on the measured time of one row
  std::string json;
  FactorPrecision precision = GroupedSolverSettings{}.factor_precision;
  double gap_tolerance_rel = GroupedSolverSettings{}.gap_tolerance_rel;
};

// The beam at resolution k: 4k x k x k cells, 24 k^3 tets.
FemModel Beam(int k) { return experiments::MakeBeam(experiments::PerformanceBeam(k)); }

struct Timing {
  double median_ms = 0, p99_ms = 0, max_ms = 0;
  int steps = 0;
};

Timing Summarize(std::vector<double> ms) {
  Timing t;
  if (ms.empty()) return t;
  t.steps = static_cast<int>(ms.size());
  t.median_ms = client::Percentile(&ms, 0.5);
  t.p99_ms = client::Percentile(&ms, 0.99);
  t.max_ms = ms.back();  // sorted by Percentile
  return t;
}

double Ms(Clock::time_point a, Clock::time_point b) {
  return 1e3 * std::chrono::duration<double>(b - a).count();
}

long ResidentKb() {
  std::ifstream status("/proc/self/status");
  std::string key;
  long value = 0;
  while (status >> key) {
    if (key == "VmRSS:") {
      status >> value;
      return value;
    }
    status.ignore(1 << 20, '\n');
  }
  return 0;
}

struct Row {
  std::string method, mode;
  int k, tets, groups, threads;
  Timing step;
  double floor_ms, gap_rel, tip_z_m;
  long rss_kb;
  double tip_z_at_reference_steps_m;  // tip after as many steps as the reference row ran
  double bind_iterations_mean;        // CG iterations (robust) or updates (faithful) per step
};

// One bare substitution over all groups (forward + backward with each group's factor).
double FloorMs(const GroupedSolver& solver, int repetitions) {
  std::vector<Eigen::VectorXd> b, y;
  std::vector<GroupWork> work;
  for (int g = 0; g < solver.num_groups(); ++g) {
    const int n = 3 * solver.group(g).num_free_nodes();
    b.push_back(Eigen::VectorXd::LinSpaced(n, -1.0, 1.0));
    y.push_back(Eigen::VectorXd::Zero(n));
    work.push_back(solver.group(g).MakeWork());
  }
  std::vector<double> ms;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = Clock::now();
    for (int g = 0; g < solver.num_groups(); ++g) {
      if (b[g].size() > 0) solver.group(g).factor()->Solve(b[g], &y[g], &work[g].factor_work);
    }
    ms.push_back(Ms(start, Clock::now()));
  }
  return Summarize(ms).median_ms;
}

GroupedSolverSettings Settings(const Options& o, const FemModel& model, int groups, BindMode mode,
                               int threads) {
  GroupedSolverSettings s;
  s.partition.groups = groups;
  s.bind_mode = mode;
  s.threads = threads;
  s.factor_precision = o.precision;
  s.gap_tolerance_rel = o.gap_tolerance_rel;
  if (mode == BindMode::kFaithful) {
    // The paper gives no k and no iteration count: half the sufficient bound, 10 iterations.
    GroupedSolverSettings probe = s;
    probe.bind_coefficient_n_per_m = 1.0;
    const double bound = GroupedSolver(&model, probe).bind_bounds().sufficient_n_per_m;
    s.bind_coefficient_n_per_m = bound > 0 ? 0.5 * bound : 1.0;
    s.bind_iterations = 10;
  }
  return s;
}

// groups = 0: the count ChooseGroupCount picks (the "auto" setting), mode "robust-auto".
Row RunGrouped(const Options& o, const FemModel& model, int k, int groups, BindMode mode,
               int threads) {
  GroupedSolverSettings s = Settings(o, model, groups, mode, threads);
  const bool automatic = groups == 0;
  if (automatic)
    s.partition.groups = groups = ChooseGroupCount(model, s.partition, s.rotation_fit).groups;
  GroupedSolver solver(&model, s);
  BodyState state = RestState(model);
  for (int i = 0; i < o.warmup; ++i) solver.Step(&state);
  std::vector<double> ms;
  double gap = 0.0, spent = 0.0, tip_at_reference = 0.0;
  long bind_iterations = 0;
  while (static_cast<int>(ms.size()) < o.steps &&
         (spent < 1e3 * o.row_seconds || ms.size() < 100)) {
    const auto start = Clock::now();
    const GroupedStepReport report = solver.Step(&state);
    ms.push_back(Ms(start, Clock::now()));
    gap = std::max(gap, report.gap_m);
    bind_iterations += report.bind_iterations;
    spent += ms.back();
    if (o.warmup + static_cast<int>(ms.size()) == o.warmup + o.reference_steps) {
      tip_at_reference = experiments::TipDisplacement(model, state).z();
    }
  }
  Row row{"grouped",
          mode == BindMode::kFaithful ? "faithful" : (automatic ? "robust-auto" : "robust"),
          k,
          model.mesh().num_tets(),
          groups,
          threads,
          Summarize(ms),
          FloorMs(solver, 200),
          gap / solver.object_size_m(),
          experiments::TipDisplacement(model, state).z(),
          ResidentKb(),
          tip_at_reference,
          static_cast<double>(bind_iterations) / static_cast<double>(ms.size())};
  return row;
}

Row RunReference(const Options& o, const FemModel& model, int k) {
  ReferenceSolver solver(&model, {});
  BodyState state = RestState(model);
  std::vector<double> ms;
  for (int i = 0; i < o.warmup + o.reference_steps; ++i) {
    const auto start = Clock::now();
    solver.Step(&state);
    if (i >= o.warmup) ms.push_back(Ms(start, Clock::now()));
  }
  const double tip = experiments::TipDisplacement(model, state).z();
  return {
      "corotated-reference", "-", k,  model.mesh().num_tets(), 0, 1, Summarize(ms), 0.0, 0.0, tip,
      ResidentKb(),          tip, 0.0};
}

void Print(const Row& r) {
  std::printf(
      "%-20s %-11s %7d %3d %2d  median %8.3f  p99 %8.3f  max %8.3f ms  floor %7.3f  step/floor "
      "%5.2f  "
      "gap %.1e  bind it %.1f  tip_z %.5f m (%.5f at the reference's step)  rss %ld kB\n",
      r.method.c_str(), r.mode.c_str(), r.tets, r.groups, r.threads, r.step.median_ms,
      r.step.p99_ms, r.step.max_ms, r.floor_ms,
      r.floor_ms > 0 ? r.step.median_ms / r.floor_ms : 0.0, r.gap_rel, r.bind_iterations_mean,
      r.tip_z_m, r.tip_z_at_reference_steps_m, r.rss_kb);
  std::fflush(stdout);
}

struct Headline {
  int max_tets_1thread = 0, max_tets_2threads = 0, max_k1 = 0, max_k2 = 0;
  // The count groups.count = "auto" chose at those sizes (by accuracy, docs/SOLVER.md).
  int groups_chosen_1thread = 0, groups_chosen_2threads = 0;
  double speedup_24k = 0.0;         // reference median / robust-auto median, 1 thread
  double tip_difference_24k = 0.0;  // |tip / reference tip - 1| after the reference's steps
};

std::string Json(const std::vector<Row>& rows, const Headline& h, const Options& o) {
  std::ostringstream j;
  j.precision(6);
  j << "{\n  \"settings\": {\"factor_precision\": \""
    << (o.precision == FactorPrecision::kSingle ? "single" : "double")
    << "\", \"gap_tolerance_rel\": " << o.gap_tolerance_rel << "},\n  \"rows\": [\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    j << "    {\"method\": \"" << r.method << "\", \"mode\": \"" << r.mode
      << "\", \"tets\": " << r.tets << ", \"groups\": " << r.groups
      << ", \"threads\": " << r.threads << ", \"step_ms_median\": " << r.step.median_ms
      << ", \"step_ms_p99\": " << r.step.p99_ms << ", \"step_ms_max\": " << r.step.max_ms
      << ", \"steps\": " << r.step.steps << ", \"floor_ms\": " << r.floor_ms
      << ", \"gap_rel\": " << r.gap_rel << ", \"bind_iterations_mean\": " << r.bind_iterations_mean
      << ", \"tip_z_m\": " << r.tip_z_m
      << ", \"tip_z_at_reference_steps_m\": " << r.tip_z_at_reference_steps_m
      << ", \"rss_kb\": " << r.rss_kb << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
  }
  j << "  ],\n  \"headline\": {\"max_tets_1khz_1thread\": " << h.max_tets_1thread
    << ", \"max_resolution_1thread\": " << h.max_k1
    << ", \"max_tets_1khz_2threads\": " << h.max_tets_2threads
    << ", \"max_resolution_2threads\": " << h.max_k2
    << ", \"groups_chosen\": {\"1thread\": " << h.groups_chosen_1thread
    << ", \"2threads\": " << h.groups_chosen_2threads << "}"
    << ", \"speedup_vs_reference_24k\": " << h.speedup_24k
    << ", \"tip_difference_vs_reference_24k\": " << h.tip_difference_24k << "}\n}\n";
  return j.str();
}

// Largest resolution whose robust solver at its defaults (auto group count) has p99 <= the
// budget, by bisection on k in [lo, hi) (0 if lo does not hold).
int LargestWithinBudget(const Options& o, int threads, int lo, int hi) {
  Options probe = o;
  probe.steps = std::min(o.steps, 300);
  const auto holds = [&](int k) {
    const FemModel model = Beam(k);
    return RunGrouped(probe, model, k, 0, BindMode::kRobust, threads).step.p99_ms <= kBudgetMs;
  };
  if (!holds(lo)) return 0;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (holds(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"hapfem-bench: grouped solver step time against size, groups, mode and threads"};
  app.add_flag("--quick", o.quick, "small sweep that finishes in under 2 minutes");
  app.add_option("--steps", o.steps, "measured steps per grouped row")->capture_default_str();
  app.add_option("--json", o.json, "write the results here as JSON");
  app.add_option("--precision", o.precision, "precision of the group factors")
      ->transform(CLI::CheckedTransformer(std::map<std::string, FactorPrecision>{
          {"double", FactorPrecision::kDouble}, {"single", FactorPrecision::kSingle}}))
      ->capture_default_str();
  app.add_option("--gap-tolerance", o.gap_tolerance_rel, "robust bind's gap tolerance / size")
      ->capture_default_str();
  std::vector<int> only_resolutions, only_groups;
  app.add_option("--resolutions", only_resolutions,
                 "only these k (4k x k x k cells, 24 k^3 tets); default 4 6 8 10 15");
  app.add_option("--groups", only_groups, "only these group counts; default 1 2 3 4 8 16");
  bool no_headline = false;
  app.add_flag("--no-headline", no_headline, "skip the bisection for the headline");
  std::vector<int> interleaved;
  constexpr int kInterleavedRounds = 10, kInterleavedBlock = 100;
  app.add_option("--interleaved", interleaved,
                 "only the step ratios between --groups (robust, 1 thread) at these k, the "
                 "solvers stepped in turns (" +
                     std::to_string(kInterleavedRounds) + " rounds of " +
                     std::to_string(kInterleavedBlock) + " steps each)");
  CLI11_PARSE(app, argc, argv);
  if (!interleaved.empty()) {
    const std::vector<int> groups = only_groups.empty() ? std::vector<int>{2, 8, 16} : only_groups;
    for (int k : interleaved) {
      const FemModel model = Beam(k);
      GroupedSolverSettings s;
      s.factor_precision = o.precision;
      s.gap_tolerance_rel = o.gap_tolerance_rel;
      for (const bench::InterleavedRow& r : bench::MeasureInterleaved(
               model, s, groups, o.warmup, kInterleavedRounds, kInterleavedBlock))
        std::printf(
            "interleaved %7d tets %3d groups  median %8.3f  p99 %8.3f ms  bind it %.1f  "
            "/ %d groups %.2f\n",
            model.mesh().num_tets(), r.groups, r.median_ms, r.p99_ms, r.bind_iterations_mean,
            groups.front(), r.ratio_to_first);
      std::fflush(stdout);
    }
    return 0;
  }

  std::vector<int> resolutions = {4, 6, 8, 10, 15};  // 1.5k, 5.2k, 12k, 24k, 81k tets
  std::vector<int> group_counts = {1, 2, 3, 4, 8, 16};
  std::vector<int> thread_counts = {1, 2};
  if (o.quick) {
    resolutions = {4, 6};
    group_counts = {1, 4, 8};
    o.steps = 200;
    o.reference_steps = 10;
    o.row_seconds = 5.0;
  }
  if (!only_resolutions.empty()) resolutions = only_resolutions;
  if (!only_groups.empty()) group_counts = only_groups;
  std::vector<Row> rows;
  const Row* reference_24k = nullptr;
  const Row* auto_24k = nullptr;
  rows.reserve(resolutions.size() * (1 + thread_counts.size() * (2 * group_counts.size() + 1)));
  for (int k : resolutions) {
    const FemModel model = Beam(k);
    rows.push_back(RunReference(o, model, k));
    Print(rows.back());
    if (k == 10) reference_24k = &rows.back();
    for (int threads : thread_counts) {
      if (!GroupCountCandidates(model.mesh().num_tets()).empty()) {  // auto needs 40 tets
        rows.push_back(RunGrouped(o, model, k, 0, BindMode::kRobust, threads));
        Print(rows.back());
        if (k == 10 && threads == 1) auto_24k = &rows.back();
      }
      for (BindMode mode : {BindMode::kRobust, BindMode::kFaithful}) {
        for (int g : group_counts) {
          if (g > 4 * k) continue;
          rows.push_back(RunGrouped(o, model, k, g, mode, threads));
          Print(rows.back());
        }
      }
    }
  }
  // The bisection's upper end is exclusive: k <= 10 (24,000 tets) in the quick run, so that it
  // can reach the two-thread target (20,000), k <= 15 in the full one.
  const int k_beyond = o.quick ? 11 : 16;
  const int max_k1 = no_headline ? 0 : LargestWithinBudget(o, 1, 3, k_beyond);
  const int max_k2 = no_headline ? 0 : LargestWithinBudget(o, 2, 3, k_beyond);
  Headline h;
  h.max_tets_1thread = 24 * max_k1 * max_k1 * max_k1;
  h.max_tets_2threads = 24 * max_k2 * max_k2 * max_k2;
  h.max_k1 = max_k1;
  h.max_k2 = max_k2;
  const auto chosen = [](int k) {
    return k > 0 ? ChooseGroupCount(Beam(k), {}, GroupedSolverSettings{}.rotation_fit).groups : 0;
  };
  h.groups_chosen_1thread = chosen(max_k1);
  h.groups_chosen_2threads = chosen(max_k2);
  if (reference_24k && auto_24k) {
    h.speedup_24k = reference_24k->step.median_ms / auto_24k->step.median_ms;
    h.tip_difference_24k = std::abs(
        auto_24k->tip_z_at_reference_steps_m / reference_24k->tip_z_at_reference_steps_m - 1.0);
  }
  std::printf(
      "headline: largest beam holding 1 kHz (p99 <= %.1f ms, robust, auto group count): %d tets "
      "(1 thread, %d groups), %d tets (2 threads, %d groups); at 24k tets: %.1fx faster than the "
      "reference, tip %.2f%% from it\n",
      kBudgetMs, h.max_tets_1thread, h.groups_chosen_1thread, h.max_tets_2threads,
      h.groups_chosen_2threads, h.speedup_24k, 100 * h.tip_difference_24k);
  if (!o.json.empty()) {
    std::ofstream(o.json) << Json(rows, h, o);
  }
  return 0;
}
