#pragma once
// hapfem-load's run (docs/CLIENTS.md): N sessions on one thread — haptic ones sending poses of
// a scripted motion at their rate, viewers taking vertex frames, observers taking stats —
// for a bounded time, measuring everything per session and per time window, and the server's
// own counters (/metrics) before and after.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "clients/connection.h"
#include "clients/probe_motion.h"
#include "clients/statistics.h"

namespace hapfem::client {

/// Where a run stands, once a second (LoadSettings::on_progress).
struct LoadProgress {
  double elapsed_s = 0, duration_s = 0;
  int connected = 0, sessions = 0;  // sessions up now, of those started
  uint64_t poses_answered = 0;      // so far, all haptic sessions
  uint64_t frames_completed = 0;    // so far, all viewers
  double latency_p99_ms = 0;        // pose -> contact model over the last window
};

struct LoadSettings {
  std::string host = "127.0.0.1";
  uint16_t port = 47600, http_port = 47601;  // http_port 0: do not read /metrics
  int haptic = 1, viewers = 0, observers = 0;
  double pose_rate_hz = 1000.0, frame_rate_hz = 60.0, stats_rate_hz = 10.0;
  double duration_s = 5.0;
  MotionSettings motion;
  std::optional<protocol::Key> key;  // the sealed mode (--key-file)
  double spacing_m = 0.05;           // haptic sessions' probes, side by side along x
  double window_s = 0.1;             // the time series' resolution
  double connect_timeout_s = 6.0;
  /// Called on the run's thread once a second while the load runs (hapfem-load's progress
  /// line); none: quiet.
  std::function<void(const LoadProgress&)> on_progress;
};

struct SessionResult {
  std::string name;
  wire::Role role = wire::Role::Haptic;
  bool connected = false;  // got its Welcome
  CloseReason close_reason = CloseReason::kNone;
  std::string reject;  // the server's reason and detail, if it refused the session
  ConnectionCounters counters;
  int64_t smoothed_rtt_ns = 0, min_rtt_ns = 0;
  std::vector<int64_t> latencies_ns;  // pose -> contact model, per answered pose
  uint64_t poses_late = 0;            // pose times this client missed by more than a period
  uint64_t frames_seen = 0;           // frames the server sent it (from the frame ids)
};

/// One time window of the run.
struct LoadWindow {
  double t_s = 0;  // its start, from the run's start
  uint64_t poses_answered = 0;
  double latency_p50_ms = 0, latency_p99_ms = 0;  // over the window's answered poses
  double model_gap_p99_ms = 0;                    // contact-model inter-arrival, every session
  uint64_t frames_completed = 0;
  double server_step_p99_ms = 0;  // the newest Stats in the window (0: none)
};

/// hapfemd's counters from /metrics (ok false if it could not be read).
struct ServerCounters {
  bool ok = false;
  double ticks_run = 0, ticks_missed = 0, ticks_late = 0;
  double period_error_p50_s = 0, period_error_p99_s = 0, period_error_p999_s = 0,
         period_error_max_s = 0;
  double step_p50_s = 0, step_p99_s = 0, step_max_s = 0;
  double datagrams_dropped = 0;
};

struct LoadResult {
  LoadSettings settings;
  double duration_s = 0;  // measured from the first pose to the end
  std::vector<SessionResult> sessions;
  std::vector<LoadWindow> windows;
  ServerCounters before, after;
};

/// @throws std::runtime_error for a host that is not loopback unless allow_remote, or a
/// motion that cannot be made.
LoadResult RunLoad(const LoadSettings& settings);

ServerCounters ReadServerCounters(const std::string& host, uint16_t http_port);

}  // namespace hapfem::client
