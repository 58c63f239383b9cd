#include "server/metrics_page.h"

#include <spdlog/fmt/fmt.h>

#include <iterator>
#include <optional>
#include <span>

#include "server/logging.h"
#include "server/process_metrics.h"
#include "server/recorder.h"
#include "server/scene_model.h"

namespace hapfem::server {
namespace {

void Metric(std::string* out, const char* name, const char* type, const char* help) {
  fmt::format_to(std::back_inserter(*out), "# HELP {} {}\n# TYPE {} {}\n", name, help, name, type);
}

// A LatencyHistogram as a Prometheus histogram (cumulative buckets at bounds_us, +Inf, the
// sum and the count), and its largest sample as a gauge of its own, `max_name`.
void Histogram(std::string* out, const char* name, const char* help, const LatencyHistogram& h,
               std::span<const int> bounds_us, const char* max_name, const char* max_help) {
  Metric(out, name, "histogram", help);
  for (const int bound_us : bounds_us)
    fmt::format_to(std::back_inserter(*out), "{}_bucket{{le=\"{}\"}} {}\n", name, 1e-6 * bound_us,
                   h.CountAtOrBelowNs(1'000LL * bound_us));
  fmt::format_to(std::back_inserter(*out), "{}_bucket{{le=\"+Inf\"}} {}\n", name, h.count());
  fmt::format_to(std::back_inserter(*out), "{}_sum {:.9f}\n{}_count {}\n", name, h.sum_seconds(),
                 name, h.count());
  Metric(out, max_name, "gauge", max_help);
  fmt::format_to(std::back_inserter(*out), "{} {:.9f}\n", max_name, 1e-9 * h.max_ns());
}

// Exact quantiles (1 us) since the start, for the tools that report them (hapfem-load,
// bench/loop); dashboards and alerts use the histograms, which can be windowed and summed.
void Quantiles(std::string* out, const char* name, const char* help, const LatencyHistogram& h) {
  Metric(out, name, "summary", help);
  for (double q : {0.5, 0.99, 0.999})
    fmt::format_to(std::back_inserter(*out), "{}{{quantile=\"{}\"}} {:.9f}\n", name, q,
                   1e-9 * h.QuantileNs(q));
  fmt::format_to(std::back_inserter(*out), "{}_sum {:.9f}\n{}_count {}\n", name, h.sum_seconds(),
                 name, h.count());
}

// Bucket bounds, us: around the 1 ms tick for the step, from tens of microseconds for the
// period error, to tens of milliseconds for the pose -> force latency (a tick or two of waiting).
constexpr int kStepBoundsUs[] = {50,  100, 200,  300,  400,  500,  600,   700,
                                 800, 900, 1000, 1500, 2000, 5000, 10000, 20000};
constexpr int kPeriodErrorBoundsUs[] = {10, 25, 50, 100, 250, 500, 1000, 2000, 5000, 20000};
constexpr int kLatencyBoundsUs[] = {250, 500, 750, 1000, 1500, 2000, 3000, 5000, 10000, 20000};

template <typename T>
void Value(std::string* out, const char* name, const char* type, const char* help, T value) {
  Metric(out, name, type, help);
  fmt::format_to(std::back_inserter(*out), "{} {}\n", name, value);
}

// One line per probe in use: name{probe="slot"} value. The probe slot bounds the series (at
// most kMaxProbes); a new session in a slot starts its counters again, which Prometheus' rate()
// takes as a counter reset.
template <typename ValueOf>
void PerProbe(std::string* out, const SessionManager& sessions, const char* name, const char* type,
              const char* help, ValueOf value_of) {
  Metric(out, name, type, help);
  for (const auto& [id, s] : sessions.sessions())
    if (s.probe_slot >= 0)
      fmt::format_to(std::back_inserter(*out), "{}{{probe=\"{}\"}} {}\n", name, s.probe_slot,
                     value_of(s));
}

}  // namespace

std::string PrometheusText(const LoopMetrics& loop, const SessionManager& sessions) {
  std::string out;
  const auto load = [](const std::atomic<int64_t>& a) { return a.load(std::memory_order_relaxed); };
  Metric(&out, "hapfem_build_info", "gauge",
         "The build: version, protocol, compiler and flags (the replay's fingerprint). Always 1.");
  fmt::format_to(std::back_inserter(out),
                 "hapfem_build_info{{version=\"{}\",protocol=\"{}\",build=\"{}\"}} 1\n",
                 HAPFEM_VERSION, wire::kProtocolVersion, BuildFingerprint());
  if (const std::optional<ProcessMetrics> p = ReadProcessMetrics()) {
    Value(&out, "process_cpu_seconds_total", "counter", "User and system CPU time, seconds.",
          p->cpu_seconds);
    Value(&out, "process_resident_memory_bytes", "gauge", "Resident memory size, bytes.",
          p->resident_bytes);
    Value(&out, "process_virtual_memory_bytes", "gauge", "Virtual memory size, bytes.",
          p->virtual_bytes);
    Value(&out, "process_open_fds", "gauge", "Open file descriptors.", p->open_fds);
    Value(&out, "process_max_fds", "gauge", "The limit of open file descriptors.", p->max_fds);
    Value(&out, "process_start_time_seconds", "gauge",
          "Start time of the process, seconds since the Unix epoch.",
          fmt::format("{:.2f}", p->start_time_s));
  }
  Histogram(&out, "hapfem_tick_period_error_seconds",
            "Start of each tick minus the earliest deadline not yet run (more than a period when "
            "ticks were skipped).",
            loop.period_error, kPeriodErrorBoundsUs, "hapfem_tick_period_error_max_seconds",
            "Largest tick period error since the start.");
  Histogram(&out, "hapfem_tick_step_seconds", "Time each tick took (contact, step, publish).",
            loop.step_time, kStepBoundsUs, "hapfem_tick_step_max_seconds",
            "Longest tick since the start.");
  Quantiles(&out, "hapfem_tick_period_error_quantile_seconds",
            "Tick period error since the start, exact quantiles (1 us).", loop.period_error);
  Quantiles(&out, "hapfem_tick_step_quantile_seconds",
            "Tick step time since the start, exact quantiles (1 us).", loop.step_time);
  Histogram(&out, "hapfem_pose_to_force_seconds",
            "From a probe pose's datagram taken to the first contact model computed at it sent.",
            sessions.pose_to_force(), kLatencyBoundsUs, "hapfem_pose_to_force_max_seconds",
            "Longest pose -> force time since the start.");
  Value(&out, "hapfem_ticks_run_total", "counter", "Ticks run.", load(loop.ticks_run));
  Value(&out, "hapfem_ticks_missed_total", "counter",
        "Ticks skipped because the loop was late (run + missed = ticks due).",
        load(loop.ticks_missed));
  Value(&out, "hapfem_ticks_late_total", "counter",
        "Ticks started later than loop.late_threshold_us after their deadline.",
        load(loop.ticks_late));
  Value(&out, "hapfem_solver_resets_total", "counter", "Solver resets (NaN or runaway).",
        load(loop.resets));
  Value(&out, "hapfem_log_lines_dropped_total", "counter",
        "Log lines dropped because the logging queue was full (stderr or the file not keeping "
        "up).",
        LogLinesDropped());
  Value(&out, "hapfem_solver_iterations", "gauge", "Bind iterations of the last tick.",
        load(loop.solver_iterations));
  Value(&out, "hapfem_solver_iterations_max", "gauge", "Most bind iterations in one tick.",
        load(loop.solver_iterations_max));
  Value(&out, "hapfem_interface_gap_meters", "gauge",
        "Largest distance between copies of a shared node after the last tick's bind.",
        loop.interface_gap_m.load(std::memory_order_relaxed));
  Value(&out, "hapfem_group_rotation_spread_radians", "gauge",
        "The grouped solver's accuracy indicator: the largest angle between an element's "
        "rotation and its group's over the solver's last pass through the body.",
        loop.rotation_spread_rad.load(std::memory_order_relaxed));
  if (const SceneModel* scene = sessions.current_scene()) {
    Value(&out, "hapfem_group_rotation_tolerance_radians", "gauge",
          "The scene's groups.rotation_tolerance_rad: a spread above it is logged.",
          scene->scene().config.group_rotation_tolerance_rad);
  }
  Value(&out, "hapfem_recording_dropped_total", "counter",
        "Tick records the recorder could not take (a recording with gaps does not replay).",
        load(loop.record_dropped));
  Value(&out, "hapfem_sim_tick", "gauge", "Newest tick index seen by the network thread.",
        sessions.newest_tick());

  const NetCounters& c = sessions.counters();
  Value(&out, "hapfem_datagrams_received_total", "counter", "Datagrams received.", c.received);
  Value(&out, "hapfem_datagrams_applied_total", "counter",
        "Datagrams received and applied (received = applied + dropped).", c.applied);
  Metric(&out, "hapfem_datagrams_dropped_total", "counter",
         "Datagrams received and dropped, by reason.");
  for (size_t r = 0; r < c.dropped.size(); ++r) {
    fmt::format_to(std::back_inserter(out), "hapfem_datagrams_dropped_total{{reason=\"{}\"}} {}\n",
                   DropReasonName(static_cast<DropReason>(r)), c.dropped[r]);
  }
  Value(&out, "hapfem_datagrams_sent_total", "counter", "Datagrams sent.", c.sent);
  Value(&out, "hapfem_send_failures_total", "counter", "Datagrams the socket refused.",
        c.send_failures);
  Value(&out, "hapfem_bytes_received_total", "counter", "Bytes received.", c.bytes_in);
  Value(&out, "hapfem_bytes_sent_total", "counter", "Bytes sent.", c.bytes_out);
  Value(&out, "hapfem_unvalidated_bytes_received_total", "counter",
        "Bytes from addresses without a session.", c.unvalidated_bytes_in);
  Value(&out, "hapfem_unvalidated_bytes_sent_total", "counter",
        "Bytes to addresses without a session (never more than received from each request).",
        c.unvalidated_bytes_out);
  Value(&out, "hapfem_replies_withheld_total", "counter",
        "Answers not sent because they were larger than the unvalidated request.",
        c.replies_withheld);
  Value(&out, "hapfem_challenges_total", "counter", "Challenges sent.", c.challenges);
  Value(&out, "hapfem_rejects_total", "counter", "Rejects sent.", c.rejects);
  Value(&out, "hapfem_sessions_opened_total", "counter", "Sessions opened.", c.sessions_opened);
  Value(&out, "hapfem_sessions_timed_out_total", "counter", "Sessions dropped for silence.",
        c.sessions_timed_out);
  Value(&out, "hapfem_frames_over_budget_total", "counter",
        "Vertex frames not sent because the session's byte budget was spent "
        "(sessions.session_bytes_per_s).",
        c.frames_over_budget);
  Value(&out, "hapfem_sessions_probe_idle_total", "counter",
        "Sessions dropped for holding a probe without sending poses (sessions.probe_idle_ms).",
        c.probes_idle);
  Value(&out, "hapfem_control_retransmissions_total", "counter",
        "Reliable control datagrams sent again.", c.retransmissions);
  Value(&out, "hapfem_errors_sent_total", "counter",
        "Errors sent to sessions for datagrams refused (docs/PROTOCOL.md section 4).",
        c.errors_sent);
  Value(&out, "hapfem_errors_withheld_total", "counter",
        "Errors not sent: over the budget of one per code per 2 s per session.", c.errors_withheld);
  Metric(&out, "hapfem_commands_refused_total", "counter",
         "Commands refused before they were carried out: the role may not send them "
         "([authority]), or the session sent them too often (authority.commands_per_s).");
  fmt::format_to(std::back_inserter(out),
                 "hapfem_commands_refused_total{{reason=\"not_allowed\"}} {}\n"
                 "hapfem_commands_refused_total{{reason=\"rate_limited\"}} {}\n",
                 c.commands_not_allowed, c.commands_rate_limited);
  Value(&out, "hapfem_sessions", "gauge", "Sessions open.", sessions.sessions().size());

  Metric(&out, "hapfem_role_sessions", "gauge", "Sessions open, by role.");
  for (const wire::Role role :
       {wire::Role::Haptic, wire::Role::Viewer, wire::Role::Observer, wire::Role::LoadTest}) {
    size_t n = 0;
    for (const auto& [id, s] : sessions.sessions()) n += s.role == role;
    fmt::format_to(std::back_inserter(out), "hapfem_role_sessions{{role=\"{}\"}} {}\n",
                   wire::EnumNameRole(role), n);
  }
  PerProbe(&out, sessions, "hapfem_probe_datagrams_received_total", "counter",
           "Datagrams received from the session holding each probe.",
           [](const Session& s) { return s.counters.received; });
  PerProbe(&out, sessions, "hapfem_probe_datagrams_sent_total", "counter",
           "Datagrams sent to the session holding each probe.",
           [](const Session& s) { return s.counters.sent; });
  PerProbe(&out, sessions, "hapfem_probe_poses_total", "counter", "Probe poses applied, per probe.",
           [](const Session& s) { return s.counters.poses; });
  PerProbe(&out, sessions, "hapfem_probe_poses_lost_total", "counter",
           "Probe poses missing from the sequence (loss), per probe.",
           [](const Session& s) { return s.counters.poses_lost; });
  PerProbe(&out, sessions, "hapfem_probe_poses_reordered_total", "counter",
           "Probe poses older than the newest applied (reordering), dropped, per probe.",
           [](const Session& s) { return s.counters.poses_reordered; });
  PerProbe(&out, sessions, "hapfem_probe_rtt_seconds", "gauge",
           "Smoothed round-trip time of the session holding each probe (0 before the first echo).",
           [](const Session& s) { return 1e-9 * s.clock.smoothed_rtt_ns(); });
  return out;
}

std::string LoopLogWindow::Line(const LoopMetrics& loop, const SessionManager& sessions) {
  loop.period_error.CopyTo(&period_now_);
  loop.step_time.CopyTo(&step_now_);
  const int64_t ticks = loop.ticks_run.load(), missed = loop.ticks_missed.load(),
                late = loop.ticks_late.load();
  const auto us = [](int64_t ns) { return 1e-3 * ns; };
  const int64_t max_period = loop.period_error.max_ns(), max_step = loop.step_time.max_ns();
  std::string line = fmt::format(
      "loop: {} ticks, {} missed, {} late; step p50 {:.0f} us p99 {:.0f} us p99.9 {:.0f} us; "
      "period error p50 {:.0f} us p99 {:.0f} us; sessions {}; datagrams in {} out {} dropped {}",
      ticks - ticks_before_, missed - missed_before_, late - late_before_,
      us(step_now_.QuantileSinceNs(step_before_, 0.5, max_step)),
      us(step_now_.QuantileSinceNs(step_before_, 0.99, max_step)),
      us(step_now_.QuantileSinceNs(step_before_, 0.999, max_step)),
      us(period_now_.QuantileSinceNs(period_before_, 0.5, max_period)),
      us(period_now_.QuantileSinceNs(period_before_, 0.99, max_period)), sessions.sessions().size(),
      sessions.counters().received, sessions.counters().sent, sessions.counters().total_dropped());
  std::swap(period_before_, period_now_);
  std::swap(step_before_, step_now_);
  ticks_before_ = ticks;
  missed_before_ = missed;
  late_before_ = late;
  return line;
}

}  // namespace hapfem::server
