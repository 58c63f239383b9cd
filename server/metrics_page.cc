#include "server/metrics_page.h"

#include <spdlog/fmt/fmt.h>

#include <iterator>

#include "server/logging.h"

namespace hapfem::server {
namespace {

void Metric(std::string* out, const char* name, const char* type, const char* help) {
  fmt::format_to(std::back_inserter(*out), "# HELP {} {}\n# TYPE {} {}\n", name, help, name, type);
}

void Summary(std::string* out, const char* name, const char* help, const LatencyHistogram& h) {
  Metric(out, name, "summary", help);
  for (double q : {0.5, 0.99, 0.999})
    fmt::format_to(std::back_inserter(*out), "{}{{quantile=\"{}\"}} {:.9f}\n", name, q,
                   1e-9 * h.QuantileNs(q));
  fmt::format_to(std::back_inserter(*out), "{}_sum {:.9f}\n{}_count {}\n", name, h.sum_seconds(),
                 name, h.count());
  fmt::format_to(std::back_inserter(*out), "{}_max {:.9f}\n", name, 1e-9 * h.max_ns());
}

template <typename T>
void Value(std::string* out, const char* name, const char* type, const char* help, T value) {
  Metric(out, name, type, help);
  fmt::format_to(std::back_inserter(*out), "{} {}\n", name, value);
}

// One line per session: name{session="id"} value.
template <typename ValueOf>
void PerSession(std::string* out, const SessionManager& sessions, const char* name,
                const char* type, const char* help, ValueOf value_of) {
  Metric(out, name, type, help);
  for (const auto& [id, s] : sessions.sessions())
    fmt::format_to(std::back_inserter(*out), "{}{{session=\"{:016x}\"}} {}\n", name, id,
                   value_of(s));
}

}  // namespace

std::string PrometheusText(const LoopMetrics& loop, const SessionManager& sessions) {
  std::string out;
  const auto load = [](const std::atomic<int64_t>& a) { return a.load(std::memory_order_relaxed); };
  Summary(&out, "hapfem_tick_period_error_seconds",
          "Start of each tick minus the earliest deadline not yet run (more than a period when "
          "ticks were skipped).",
          loop.period_error);
  Summary(&out, "hapfem_tick_step_seconds", "Time each tick took (contact, step, publish).",
          loop.step_time);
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
  Value(&out, "hapfem_control_retransmissions_total", "counter",
        "Reliable control datagrams sent again.", c.retransmissions);
  Value(&out, "hapfem_sessions", "gauge", "Sessions open.", sessions.sessions().size());

  Metric(&out, "hapfem_session_datagrams_total", "counter", "Datagrams per session and direction.");
  for (const auto& [id, s] : sessions.sessions()) {
    fmt::format_to(
        std::back_inserter(out),
        "hapfem_session_datagrams_total{{session=\"{:016x}\",role=\"{}\",direction=\"in\"}} {}\n"
        "hapfem_session_datagrams_total{{session=\"{:016x}\",role=\"{}\",direction=\"out\"}} {}\n",
        id, wire::EnumNameRole(s.role), s.counters.received, id, wire::EnumNameRole(s.role),
        s.counters.sent);
  }
  PerSession(&out, sessions, "hapfem_session_poses_total", "counter",
             "Probe poses applied per session.", [](const Session& s) { return s.counters.poses; });
  PerSession(&out, sessions, "hapfem_session_poses_lost_total", "counter",
             "Probe poses missing from a session's sequence (loss).",
             [](const Session& s) { return s.counters.poses_lost; });
  PerSession(&out, sessions, "hapfem_session_poses_reordered_total", "counter",
             "Probe poses older than the newest applied (reordering), dropped.",
             [](const Session& s) { return s.counters.poses_reordered; });
  PerSession(&out, sessions, "hapfem_session_rtt_seconds", "gauge",
             "Smoothed round-trip time per session (0 before the first echo).",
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
