#include "clients/load/load_run.h"

#include <poll.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "clients/client.h"
#include "clients/server_metrics.h"
#include "clients/udp_socket.h"

namespace hapfem::client {
namespace {

constexpr int64_t kProgressIntervalNs = 1'000'000'000;  // LoadSettings::on_progress

constexpr int64_t kMs = 1'000'000;

// One session of the run and what is measured on it.
struct Entry {
  std::unique_ptr<UdpSocket> socket;
  std::unique_ptr<Connection> connection;
  std::unique_ptr<ProbeMotion> motion;
  SessionResult result;
  int64_t next_pose_ns = 0, period_ns = 0, last_model_ns = 0;
  // The window being filled.
  std::vector<double> window_latencies_ms, window_gaps_ms;
  uint64_t window_frames = 0;
  float newest_step_p99_ms = 0;
};

ConnectionSettings SettingsFor(wire::Role role, const LoadSettings& s, int index) {
  ConnectionSettings c;
  c.role = role;
  c.key = s.key;
  c.client_name =
      std::string("hapfem-load-") + wire::EnumNameRole(role) + "-" + std::to_string(index);
  const float stats = static_cast<float>(s.stats_rate_hz);
  if (role == wire::Role::Haptic) {
    c.streams = {wire::StreamRate(wire::Stream::ContactModels, 1000.0f),
                 wire::StreamRate(wire::Stream::Stats, stats)};
  } else if (role == wire::Role::Viewer) {
    c.streams = {wire::StreamRate(wire::Stream::VertexFrames, static_cast<float>(s.frame_rate_hz)),
                 wire::StreamRate(wire::Stream::Stats, stats)};
  } else {
    c.streams = {wire::StreamRate(wire::Stream::Stats, stats),
                 wire::StreamRate(wire::Stream::ProxyStates, 30.0f)};
  }
  return c;
}

bool IsLoopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace

ServerCounters ReadServerCounters(const std::string& host, uint16_t http_port) {
  ServerCounters c;
  if (http_port == 0) return c;
  const std::string m = HttpGet(host, http_port, "/metrics", 2000);
  if (m.find("hapfem_ticks_run_total") == std::string::npos) return c;
  const auto v = [&](const char* name) {
    const double x = MetricValue(m, name);
    return std::isnan(x) ? 0.0 : x;
  };
  c.ok = true;
  c.ticks_run = v("hapfem_ticks_run_total");
  c.ticks_missed = v("hapfem_ticks_missed_total");
  c.ticks_late = v("hapfem_ticks_late_total");
  c.period_error_p50_s = v("hapfem_tick_period_error_quantile_seconds{quantile=\"0.5\"}");
  c.period_error_p99_s = v("hapfem_tick_period_error_quantile_seconds{quantile=\"0.99\"}");
  c.period_error_p999_s = v("hapfem_tick_period_error_quantile_seconds{quantile=\"0.999\"}");
  c.period_error_max_s = v("hapfem_tick_period_error_max_seconds");
  c.step_p50_s = v("hapfem_tick_step_quantile_seconds{quantile=\"0.5\"}");
  c.step_p99_s = v("hapfem_tick_step_quantile_seconds{quantile=\"0.99\"}");
  c.step_max_s = v("hapfem_tick_step_max_seconds");
  double dropped = 0;
  for (size_t at = m.find("\nhapfem_datagrams_dropped_total{"); at != std::string::npos;
       at = m.find("\nhapfem_datagrams_dropped_total{", at + 1)) {
    const size_t space = m.find(' ', m.find('}', at));
    dropped += std::strtod(m.c_str() + space + 1, nullptr);
  }
  c.datagrams_dropped = dropped;
  return c;
}

LoadResult RunLoad(const LoadSettings& s) {
  if (!IsLoopback(s.host))
    throw std::runtime_error("host " + s.host + ": hapfem-load talks to loopback only");
  if (s.haptic + s.viewers + s.observers < 1 || s.haptic + s.viewers + s.observers > 64)
    throw std::runtime_error("sessions: between 1 and 64 in all");
  if (!(s.duration_s > 0 && s.duration_s <= 600))
    throw std::runtime_error("duration: more than 0 and at most 600 s");
  if (!(s.pose_rate_hz > 0 && s.pose_rate_hz <= 10000))
    throw std::runtime_error("pose rate: more than 0 and at most 10000 Hz");

  LoadResult out;
  out.settings = s;
  out.before = ReadServerCounters(s.host, s.http_port);

  std::vector<std::unique_ptr<Entry>> entries;
  const auto add = [&](wire::Role role, int index) {
    auto e = std::make_unique<Entry>();
    Entry* raw = e.get();
    e->socket = std::make_unique<UdpSocket>(s.host, s.port);
    ConnectionEvents events;
    events.on_pose_answered = [raw](uint32_t, int64_t latency_ns) {
      raw->result.latencies_ns.push_back(latency_ns);
      raw->window_latencies_ms.push_back(latency_ns * 1e-6);
    };
    events.on_contact_model = [raw](const ContactSample& m) {
      if (raw->last_model_ns != 0)
        raw->window_gaps_ms.push_back((m.received_ns - raw->last_model_ns) * 1e-6);
      raw->last_model_ns = m.received_ns;
    };
    events.on_frame = [raw](uint32_t, uint64_t, std::span<const float>) { ++raw->window_frames; };
    events.on_stats = [raw](const protocol::Stats& st) {
      raw->newest_step_p99_ms = st.step_ms_p99;
    };
    UdpSocket* socket = e->socket.get();
    e->connection = std::make_unique<Connection>(
        SettingsFor(role, s, index), std::move(events),
        [socket](std::span<const uint8_t> bytes) { return socket->Send(bytes); });
    e->result.role = role;
    e->result.name = std::string(wire::EnumNameRole(role)) + "-" + std::to_string(index);
    if (role == wire::Role::Haptic) {
      MotionSettings m = s.motion;
      m.centre_m.x() += s.spacing_m * (index - 0.5 * (s.haptic - 1));
      m.seed = s.motion.seed + static_cast<uint32_t>(index);
      e->motion = std::make_unique<ProbeMotion>(m);
      e->period_ns = static_cast<int64_t>(1e9 / s.pose_rate_hz);
    }
    entries.push_back(std::move(e));
  };
  for (int i = 0; i < s.haptic; ++i) add(wire::Role::Haptic, i);
  for (int i = 0; i < s.viewers; ++i) add(wire::Role::Viewer, i);
  for (int i = 0; i < s.observers; ++i) add(wire::Role::Observer, i);

  std::vector<pollfd> fds(entries.size());
  for (size_t i = 0; i < entries.size(); ++i)
    fds[i] = {static_cast<int>(entries[i]->socket->native_handle()), POLLIN, 0};
  std::array<uint8_t, 2048> buffer;
  // One pass: wait up to wait_ns for datagrams, handle them, then every session's timers.
  const auto pump = [&](int64_t wait_ns) {
    const int wait_ms = static_cast<int>(std::clamp<int64_t>((wait_ns + kMs - 1) / kMs, 0, 1));
    if (poll(fds.data(), fds.size(), wait_ms) > 0) {
      for (size_t i = 0; i < entries.size(); ++i) {
        if (!(fds[i].revents & POLLIN)) continue;
        for (int k = 0; k < 256; ++k) {
          const size_t n = entries[i]->socket->Receive(buffer, 0);
          if (n == 0) break;
          entries[i]->connection->Receive({buffer.data(), n}, NowNs());
        }
      }
    }
    const int64_t now = NowNs();
    for (auto& e : entries) e->connection->Poll(now);
  };

  // Connect every session (all at once), bounded.
  int64_t now = NowNs();
  for (auto& e : entries) e->connection->Start(now);
  const int64_t connect_by = now + static_cast<int64_t>(s.connect_timeout_s * 1e9);
  const auto pending = [&] {
    for (auto& e : entries) {
      const ConnectionState st = e->connection->state();
      if (st == ConnectionState::kHelloSent || st == ConnectionState::kConnectSent) return true;
    }
    return false;
  };
  while (pending() && NowNs() < connect_by) pump(kMs);
  for (auto& e : entries) e->result.connected = e->connection->welcome().has_value();

  // The run.
  const int64_t start = NowNs();
  const int64_t end = start + static_cast<int64_t>(s.duration_s * 1e9);
  const int64_t window_ns = std::max<int64_t>(kMs, static_cast<int64_t>(s.window_s * 1e9));
  int64_t window_start = start;
  for (auto& e : entries) e->next_pose_ns = start;
  int64_t next_progress_ns = start + kProgressIntervalNs;
  const auto close_window = [&](int64_t window_end) {
    LoadWindow w;
    w.t_s = (window_start - start) * 1e-9;
    std::vector<double> latencies, gaps;
    for (auto& e : entries) {
      latencies.insert(latencies.end(), e->window_latencies_ms.begin(),
                       e->window_latencies_ms.end());
      gaps.insert(gaps.end(), e->window_gaps_ms.begin(), e->window_gaps_ms.end());
      w.frames_completed += e->window_frames;
      w.server_step_p99_ms = std::max<double>(w.server_step_p99_ms, e->newest_step_p99_ms);
      e->window_latencies_ms.clear();
      e->window_gaps_ms.clear();
      e->window_frames = 0;
    }
    w.poses_answered = latencies.size();
    w.latency_p50_ms = Percentile(&latencies, 0.5);
    w.latency_p99_ms = Percentile(&latencies, 0.99);
    w.model_gap_p99_ms = Percentile(&gaps, 0.99);
    out.windows.push_back(w);
    window_start = window_end;
  };
  while ((now = NowNs()) < end) {
    int64_t next_event = std::min(end, window_start + window_ns);
    for (auto& e : entries) {
      if (!e->motion || e->connection->state() != ConnectionState::kConnected) continue;
      if (now - e->next_pose_ns > 10 * e->period_ns) {  // this client fell behind: skip ahead
        e->result.poses_late += static_cast<uint64_t>((now - e->next_pose_ns) / e->period_ns);
        e->next_pose_ns = now;
      }
      while (e->next_pose_ns <= now) {
        const Eigen::Vector3d p = e->motion->At((e->next_pose_ns - start) * 1e-9);
        protocol::ProbePose pose;
        pose.pose = wire::Pose(wire::Vec3(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                          static_cast<float>(p.z())),
                               wire::Quat(1, 0, 0, 0));
        e->connection->SendPose(pose, NowNs());
        e->next_pose_ns += e->period_ns;
      }
      next_event = std::min(next_event, e->next_pose_ns);
    }
    pump(next_event - NowNs());
    if (NowNs() >= window_start + window_ns) close_window(window_start + window_ns);
    if (s.on_progress && NowNs() >= next_progress_ns && next_progress_ns < end) {
      LoadProgress p;
      p.elapsed_s = (NowNs() - start) * 1e-9;
      p.duration_s = s.duration_s;
      p.sessions = static_cast<int>(entries.size());
      for (const auto& e : entries) {
        p.connected += e->connection->state() == ConnectionState::kConnected;
        p.poses_answered += e->result.latencies_ns.size();
        p.frames_completed += e->connection->counters().frames_completed;
      }
      if (!out.windows.empty()) p.latency_p99_ms = out.windows.back().latency_p99_ms;
      s.on_progress(p);
      next_progress_ns += kProgressIntervalNs;
    }
  }
  if (window_start < end) close_window(end);
  out.duration_s = (NowNs() - start) * 1e-9;

  // Goodbyes, then the server's counters.
  now = NowNs();
  for (auto& e : entries) e->connection->Close(now);
  for (int i = 0; i < 40; ++i) pump(kMs);
  for (auto& e : entries) {
    SessionResult& r = e->result;
    const Connection& c = *e->connection;
    r.close_reason = c.close_reason();
    if (const std::optional<protocol::Reject>& j = c.reject())
      r.reject =
          std::string(wire::EnumNameRejectReason(j->reason)) + " " + std::string(j->detail.view());
    r.counters = c.counters();
    if (c.clock().valid()) {
      r.smoothed_rtt_ns = c.clock().smoothed_rtt_ns();
      r.min_rtt_ns = c.clock().min_rtt_ns();
    }
    r.frames_seen = c.frames_seen();
    out.sessions.push_back(std::move(r));
  }
  out.after = ReadServerCounters(s.host, s.http_port);
  return out;
}

}  // namespace hapfem::client
