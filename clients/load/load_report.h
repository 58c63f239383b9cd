#pragma once
// hapfem-load's figures: the summary it prints, the JSON it writes and the thresholds that
// make it exit non-zero (docs/CLIENTS.md).

#include <optional>
#include <string>
#include <vector>

#include "clients/load/load_run.h"

namespace hapfem::client {

struct LoadFigures {
  int sessions = 0, connected = 0;
  std::string first_refusal;  // why the first session that did not connect did not
  uint64_t datagrams_sent = 0, datagrams_received = 0;
  uint64_t poses_sent = 0, poses_answered = 0, poses_late = 0;
  uint64_t models_received = 0, models_lost = 0, models_reordered = 0;
  double model_loss = 0;  // lost / (received + lost), contact models of every haptic session
  uint64_t frame_chunks_received = 0, frame_chunks_lost = 0;
  double frame_chunk_loss = 0;
  double latency_p50_ms = 0, latency_p99_ms = 0, latency_p999_ms = 0, latency_max_ms = 0;
  double rtt_ms_max = 0;  // the largest smoothed round trip of a session
  uint64_t frames_completed = 0, frames_seen = 0;
  double frame_completeness = 0;  // completed / seen, every viewer
  double frame_rate_hz = 0;       // completed per viewer per second (the slowest viewer)
  // Server, over the run (from /metrics before and after).
  bool server_ok = false;
  double ticks_run = 0, ticks_missed = 0, ticks_late = 0, missed_fraction = 0;
  double period_error_p99_ms = 0, step_p99_ms = 0, datagrams_dropped = 0;
};

LoadFigures Summarise(const LoadResult& result);

struct LoadThresholds {
  std::optional<double> max_loss;            // contact models and frame chunks, fraction
  std::optional<double> max_latency_p99_ms;  // pose -> force
  std::optional<double> max_latency_p999_ms;
  std::optional<double> min_frame_completeness;  // fraction
  std::optional<double> min_frame_rate_hz;
  std::optional<double> max_missed_ticks;  // fraction of the run's ticks
};

/// One line per threshold the figures violate (every session must also have connected).
std::vector<std::string> Violations(const LoadFigures& f, const LoadThresholds& t);

std::string SummaryText(const LoadResult& result, const LoadFigures& f);
std::string Json(const LoadResult& result, const LoadFigures& f,
                 const std::vector<std::string>& violations);

}  // namespace hapfem::client
