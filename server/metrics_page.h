#pragma once
// The daemon's metrics as Prometheus text (exposition format 0.0.4), served at /metrics, and
// the one-line summary logged every few seconds. Names and meanings: docs/OPERATIONS.md
// "Metrics". Network thread.
//
// Our own rather than Debian's prometheus-cpp: its Histogram::Observe takes a std::mutex (the
// 1.x source), and the simulation thread records every tick's step and period error, where no
// lock is allowed; LatencyHistogram records with relaxed atomics, and this page reads them.

#include <string>

#include "server/latency_histogram.h"
#include "server/session_manager.h"

namespace hapfem::server {

std::string PrometheusText(const LoopMetrics& loop, const SessionManager& sessions);

/// Windowed figures of the loop for the periodic log line: quantiles of the ticks since the
/// previous line. Keeps the previous copies of the histograms.
class LoopLogWindow {
 public:
  std::string Line(const LoopMetrics& loop, const SessionManager& sessions);

 private:
  HistogramSnapshot period_before_, step_before_, period_now_, step_now_;
  int64_t ticks_before_ = 0, missed_before_ = 0, late_before_ = 0;
};

}  // namespace hapfem::server
