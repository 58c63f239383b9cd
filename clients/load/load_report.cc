#include "clients/load/load_report.h"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace hapfem::client {
namespace {

std::string Format(const char* format, auto... values) {
  char line[512];
  std::snprintf(line, sizeof line, format, values...);
  return line;
}

}  // namespace

LoadFigures Summarise(const LoadResult& r) {
  LoadFigures f;
  std::vector<double> latencies;
  double slowest_viewer_hz = -1;
  for (const SessionResult& s : r.sessions) {
    ++f.sessions;
    f.connected += s.connected;
    if (!s.connected && f.first_refusal.empty())
      f.first_refusal = s.name + ": " + (s.reject.empty() ? ToString(s.close_reason) : s.reject);
    const ConnectionCounters& c = s.counters;
    f.datagrams_sent += c.datagrams_sent;
    f.datagrams_received += c.datagrams_received;
    f.poses_sent += c.poses_sent;
    f.poses_answered += s.latencies_ns.size();
    f.poses_late += s.poses_late;
    const ChannelCounts& contact = c.channels[static_cast<size_t>(wire::Channel::Contact)];
    f.models_received += contact.received;
    f.models_lost += contact.lost;
    f.models_reordered += contact.reordered;
    const ChannelCounts& frames = c.channels[static_cast<size_t>(wire::Channel::Frames)];
    f.frame_chunks_received += frames.received;
    f.frame_chunks_lost += frames.lost;
    for (int64_t l : s.latencies_ns) latencies.push_back(l * 1e-6);
    f.rtt_ms_max = std::max(f.rtt_ms_max, s.smoothed_rtt_ns * 1e-6);
    if (s.role == wire::Role::Viewer) {
      f.frames_completed += c.frames_completed;
      f.frames_seen += s.frames_seen;
      const double hz = r.duration_s > 0 ? c.frames_completed / r.duration_s : 0;
      slowest_viewer_hz = slowest_viewer_hz < 0 ? hz : std::min(slowest_viewer_hz, hz);
    }
  }
  const auto fraction = [](double part, double whole) { return whole > 0 ? part / whole : 0.0; };
  f.model_loss = fraction(f.models_lost, f.models_received + f.models_lost);
  f.frame_chunk_loss = fraction(f.frame_chunks_lost, f.frame_chunks_received + f.frame_chunks_lost);
  f.latency_p50_ms = Percentile(&latencies, 0.5);
  f.latency_p99_ms = Percentile(&latencies, 0.99);
  f.latency_p999_ms = Percentile(&latencies, 0.999);
  f.latency_max_ms = latencies.empty() ? 0 : latencies.back();
  f.frame_completeness = fraction(f.frames_completed, f.frames_seen);
  f.frame_rate_hz = std::max(0.0, slowest_viewer_hz);
  f.server_ok = r.before.ok && r.after.ok;
  if (f.server_ok) {
    f.ticks_run = r.after.ticks_run - r.before.ticks_run;
    f.ticks_missed = r.after.ticks_missed - r.before.ticks_missed;
    f.ticks_late = r.after.ticks_late - r.before.ticks_late;
    f.missed_fraction = fraction(f.ticks_missed, f.ticks_run + f.ticks_missed);
    f.period_error_p99_ms = r.after.period_error_p99_s * 1e3;
    f.step_p99_ms = r.after.step_p99_s * 1e3;
    f.datagrams_dropped = r.after.datagrams_dropped - r.before.datagrams_dropped;
  }
  return f;
}

std::vector<std::string> Violations(const LoadFigures& f, const LoadThresholds& t) {
  std::vector<std::string> v;
  if (f.connected < f.sessions)
    v.push_back(Format("%d of %d sessions did not connect (%s)", f.sessions - f.connected,
                       f.sessions, f.first_refusal.c_str()));
  const auto above = [&](const std::optional<double>& limit, double value, const char* what) {
    if (limit && value > *limit) v.push_back(Format("%s %.6g above %.6g", what, value, *limit));
  };
  const auto below = [&](const std::optional<double>& limit, double value, const char* what) {
    if (limit && value < *limit) v.push_back(Format("%s %.6g below %.6g", what, value, *limit));
  };
  above(t.max_loss, f.model_loss, "contact-model loss");
  above(t.max_loss, f.frame_chunk_loss, "frame-chunk loss");
  if ((t.max_latency_p99_ms || t.max_latency_p999_ms) && f.poses_answered == 0)
    v.push_back("no pose was answered: no latency to judge");
  above(t.max_latency_p99_ms, f.latency_p99_ms, "pose->force latency p99 (ms)");
  above(t.max_latency_p999_ms, f.latency_p999_ms, "pose->force latency p99.9 (ms)");
  below(t.min_frame_completeness, f.frame_completeness, "frame completeness");
  below(t.min_frame_rate_hz, f.frame_rate_hz, "frame rate (Hz)");
  if (t.max_missed_ticks && !f.server_ok)
    v.push_back("missed ticks: the server's /metrics could not be read");
  above(t.max_missed_ticks, f.missed_fraction, "missed ticks (fraction)");
  return v;
}

std::string SummaryText(const LoadResult& r, const LoadFigures& f) {
  std::string s;
  const LoadSettings& c = r.settings;
  s += Format(
      "hapfem-load: %d haptic (%s, %.0f Hz), %d viewer, %d observer sessions on %s:%u "
      "for %.2f s; %d connected\n",
      c.haptic, c.motion.kind.c_str(), c.pose_rate_hz, c.viewers, c.observers, c.host.c_str(),
      c.port, r.duration_s, f.connected);
  s += Format("datagrams: %llu sent, %llu received\n",
              static_cast<unsigned long long>(f.datagrams_sent),
              static_cast<unsigned long long>(f.datagrams_received));
  if (c.haptic > 0) {
    s += Format(
        "poses: %llu sent (%llu late on this client), %llu answered; contact models "
        "%llu received, %llu lost (%.3f %%), %llu reordered\n",
        static_cast<unsigned long long>(f.poses_sent),
        static_cast<unsigned long long>(f.poses_late),
        static_cast<unsigned long long>(f.poses_answered),
        static_cast<unsigned long long>(f.models_received),
        static_cast<unsigned long long>(f.models_lost), 100 * f.model_loss,
        static_cast<unsigned long long>(f.models_reordered));
    s += Format("pose -> force latency: p50 %.3f ms, p99 %.3f ms, p99.9 %.3f ms, max %.3f ms\n",
                f.latency_p50_ms, f.latency_p99_ms, f.latency_p999_ms, f.latency_max_ms);
  }
  if (c.viewers > 0)
    s += Format(
        "vertex frames: %llu of %llu complete (%.1f %%), %.1f Hz for the slowest viewer; "
        "chunks lost %.3f %%\n",
        static_cast<unsigned long long>(f.frames_completed),
        static_cast<unsigned long long>(f.frames_seen), 100 * f.frame_completeness, f.frame_rate_hz,
        100 * f.frame_chunk_loss);
  s += Format("round trip (smoothed, worst session): %.3f ms\n", f.rtt_ms_max);
  if (f.server_ok)
    s += Format(
        "server over the run: %.0f ticks, %.0f missed (%.3f %%), %.0f late; step p99 "
        "%.3f ms, period error p99 %.3f ms (since start); %.0f datagrams dropped\n",
        f.ticks_run, f.ticks_missed, 100 * f.missed_fraction, f.ticks_late, f.step_p99_ms,
        f.period_error_p99_ms, f.datagrams_dropped);
  else
    s += "server: /metrics not read (--http-port 0, or unreachable)\n";
  return s;
}

std::string Json(const LoadResult& r, const LoadFigures& f,
                 const std::vector<std::string>& violations) {
  using nlohmann::json;
  const LoadSettings& c = r.settings;
  json out;
  out["settings"] = {{"host", c.host},
                     {"port", c.port},
                     {"haptic", c.haptic},
                     {"viewers", c.viewers},
                     {"observers", c.observers},
                     {"pose_rate_hz", c.pose_rate_hz},
                     {"frame_rate_hz", c.frame_rate_hz},
                     {"motion", c.motion.kind},
                     {"duration_s", c.duration_s}};
  out["duration_s"] = r.duration_s;
  out["totals"] = {{"sessions", f.sessions},
                   {"connected", f.connected},
                   {"datagrams_sent", f.datagrams_sent},
                   {"datagrams_received", f.datagrams_received},
                   {"poses_sent", f.poses_sent},
                   {"poses_answered", f.poses_answered},
                   {"poses_late", f.poses_late},
                   {"contact_models_received", f.models_received},
                   {"contact_models_lost", f.models_lost},
                   {"contact_models_reordered", f.models_reordered},
                   {"contact_model_loss", f.model_loss},
                   {"frame_chunks_received", f.frame_chunks_received},
                   {"frame_chunks_lost", f.frame_chunks_lost},
                   {"frame_chunk_loss", f.frame_chunk_loss},
                   {"latency_ms",
                    {{"p50", f.latency_p50_ms},
                     {"p99", f.latency_p99_ms},
                     {"p999", f.latency_p999_ms},
                     {"max", f.latency_max_ms}}},
                   {"rtt_ms_max", f.rtt_ms_max},
                   {"frames_completed", f.frames_completed},
                   {"frames_seen", f.frames_seen},
                   {"frame_completeness", f.frame_completeness},
                   {"frame_rate_hz", f.frame_rate_hz}};
  out["server"] = {{"read", f.server_ok},
                   {"ticks_run", f.ticks_run},
                   {"ticks_missed", f.ticks_missed},
                   {"ticks_late", f.ticks_late},
                   {"missed_fraction", f.missed_fraction},
                   {"step_p99_ms", f.step_p99_ms},
                   {"period_error_p99_ms", f.period_error_p99_ms},
                   {"datagrams_dropped", f.datagrams_dropped}};
  json& sessions = out["sessions"] = json::array();
  for (const SessionResult& s : r.sessions) {
    const ChannelCounts& contact = s.counters.channels[static_cast<size_t>(wire::Channel::Contact)];
    sessions.push_back({{"name", s.name},
                        {"connected", s.connected},
                        {"closed", ToString(s.close_reason)},
                        {"datagrams_sent", s.counters.datagrams_sent},
                        {"datagrams_received", s.counters.datagrams_received},
                        {"poses_sent", s.counters.poses_sent},
                        {"contact_models", contact.received},
                        {"contact_models_lost", contact.lost},
                        {"frames_completed", s.counters.frames_completed},
                        {"frames_seen", s.frames_seen},
                        {"rtt_ms", s.smoothed_rtt_ns * 1e-6},
                        {"min_rtt_ms", s.min_rtt_ns * 1e-6},
                        {"reject", s.reject}});
  }
  json& windows = out["windows"] = json::array();
  for (const LoadWindow& w : r.windows) {
    windows.push_back({{"t_s", w.t_s},
                       {"poses_answered", w.poses_answered},
                       {"latency_p50_ms", w.latency_p50_ms},
                       {"latency_p99_ms", w.latency_p99_ms},
                       {"model_gap_p99_ms", w.model_gap_p99_ms},
                       {"frames_completed", w.frames_completed},
                       {"server_step_p99_ms", w.server_step_p99_ms}});
  }
  out["violations"] = violations;
  out["passed"] = violations.empty();
  // NaN (a figure with no samples) is written as null; strings are escaped; bytes that are not
  // UTF-8 (a server's reject detail) are replaced rather than thrown on.
  return out.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace hapfem::client
