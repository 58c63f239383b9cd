// hapfemd: the hapfem simulation server (docs/OPERATIONS.md).
#include <sys/eventfd.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <asio/io_context.hpp>
#include <asio/post.hpp>
#include <asio/signal_set.hpp>

#include <atomic>
#include <cmath>
#include <csignal>
#include <exception>
#include <iostream>
#include <optional>
#include <thread>

#include "server/clock.h"
#include "server/daemon_config.h"
#include "server/http_server.h"
#include "server/logging.h"
#include "server/metrics_page.h"
#include "server/network.h"
#include "server/realtime.h"
#include "server/recorder.h"
#include "server/rendered_page.h"
#include "server/replay.h"
#include "server/scene_loader.h"
#include "server/simulation.h"

namespace hapfem::server {
namespace {

constexpr int64_t kShutdownLimitNs = 900'000'000;  // goodbyes or not, exit within a second
// /metrics is rendered at most once in this long, however many pages are asked for.
constexpr int64_t kMetricsPageIntervalNs = 100'000'000;

// The eventfd the simulation thread writes after every tick; closed last.
struct NotifyFd {
  int fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  ~NotifyFd() { close(fd); }
};

// The network thread's log lines, written by the thread that calls it.
void WriteLog(SessionManager* sessions) {
  for (const LogLine& line : sessions->TakeLog())
    spdlog::log(static_cast<spdlog::level::level_enum>(line.level), "{}", line.text);
}

struct Flags {
  std::string config = "configs/default.toml";
  DaemonOverrides overrides;
  bool check_config = false;
  ReplayOptions replay;
};

int RunReplay(const ReplayOptions& options) {
  try {
    const ReplayReport r = Replay(options);
    std::cout << "hapfemd: replayed " << r.ticks << " ticks of " << options.recording.string()
              << ": " << r.forces << " forces, " << r.mismatches
              << " differ from the recording (largest difference " << r.max_difference_n << " N)\n";
    if (!r.same_build) {
      std::cout << "hapfemd: recorded by \"" << r.recorded_build << "\", replayed by \""
                << BuildFingerprint() << "\": bit-exact replay needs the same build\n";
    }
    return r.mismatches == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "hapfemd: " << e.what() << "\n";
    return 2;
  }
}

int Run(const Flags& flags) {
  DaemonConfig config;
  std::unique_ptr<SceneRuntime> scene;
  try {
    config = ReadDaemonConfig(flags.config);
    ApplyOverrides(flags.overrides, &config);
    scene = SceneLoader::Build(config.scene, config.contact, config.tick_rate_hz, 1);
  } catch (const std::exception& e) {
    std::cerr << "hapfemd: " << e.what() << "\n";
    return 2;
  }

  // --check-config: everything but the sockets, so that a config can be checked beside the
  // daemon that runs it (its ports are taken).
  if (flags.check_config) {
    std::cout << "hapfemd: " << config.source << ": ok; " << scene->model().description()
              << "; ports not bound (udp " << config.network.bind_address << ":"
              << config.network.port;
    if (config.metrics.http) std::cout << ", metrics http 127.0.0.1:" << config.metrics.http_port;
    std::cout << ")\n";
    for (const std::string& note : scene->model().scene().notes)
      std::cout << "hapfemd: scene: " << note << "\n";
    for (const std::string& warning : scene->model().scene().warnings)
      std::cout << "hapfemd: scene: warning: " << warning << "\n";
    return 0;
  }

  const NotifyFd notify;
  LoopMetrics metrics;
  Simulation simulation(SimulationSettingsFrom(config, notify.fd), std::move(scene), &metrics);
  asio::io_context io;       // the network thread's: the poses, the sessions
  asio::io_context http_io;  // the HTTP thread's: /metrics and /healthz
  std::unique_ptr<Network> network;
  std::unique_ptr<HttpServer> http;
  RenderedPage metrics_page;
  std::atomic<bool> stop{false};
  std::atomic<int64_t> last_tick_change_ns{MonotonicNowNs()};
  int64_t last_ticks = 0;
  try {
    network = std::make_unique<Network>(&io, config, &simulation, notify.fd);
    if (config.metrics.http) {
      http = std::make_unique<HttpServer>(
          &http_io, config.metrics.http_port, [&](const std::string& path) {
            if (path == "/metrics") {
              // Rendered on the network thread (it owns the sessions) after the request came,
              // at most once per 100 ms.
              const std::optional<std::string> page = metrics_page.Fresh(
                  MonotonicNowNs(), kMetricsPageIntervalNs,
                  [&] {
                    asio::post(io, [&] {
                      metrics_page.Store(PrometheusText(metrics, network->sessions()),
                                         MonotonicNowNs());
                    });
                  },
                  std::chrono::seconds(1));
              if (!page) return HttpResponse{503, "text/plain; charset=utf-8", "not rendered\n"};
              return HttpResponse{200, "text/plain; version=0.0.4; charset=utf-8", *page};
            }
            if (path == "/healthz") {
              const bool ticking = MonotonicNowNs() - last_tick_change_ns.load() < 1'000'000'000;
              return ticking ? HttpResponse{200, "text/plain; charset=utf-8", "ok\n"}
                             : HttpResponse{503, "text/plain; charset=utf-8", "loop not ticking\n"};
            }
            return HttpResponse{404, "text/plain; charset=utf-8", "not found\n"};
          });
    }
  } catch (const std::exception& e) {
    std::cerr << "hapfemd: " << e.what() << "\n";
    return 2;
  }
  if (!config.recording.record_at_start.empty()) {
    SessionManager& sessions = network->sessions();
    auto [code, error] = sessions.commands().StartRecording(
        config.recording.record_at_start, 0, 0, *sessions.current_scene(), MonotonicNowNs());
    if (code != wire::ErrorCode::None ||
        !sessions.commands().AwaitRecordingStart(MonotonicNowNs, &error)) {
      std::cerr << "hapfemd: recording.record_at_start: " << error << "\n";
      return 2;
    }
  }
  try {
    SetUpLogging(config.logging);
  } catch (const std::exception& e) {
    std::cerr << "hapfemd: logging.file: " << e.what() << "\n";
    return 2;
  }
  spdlog::info("hapfemd {} starting: {}", HAPFEM_VERSION,
               simulation.current_scene()->model().description());
  const io::Scene& loaded = simulation.current_scene()->model().scene();
  for (const std::string& note : loaded.notes) spdlog::info("scene: {}", note);
  for (const std::string& warning : loaded.warnings) spdlog::warn("scene: {}", warning);

  std::thread sim_thread([&] {
    SteadyClock clock;
    LoopSettings loop;
    loop.period_ns = static_cast<int64_t>(std::llround(1e9 / config.tick_rate_hz));
    loop.late_threshold_ns = config.late_threshold_us * 1000LL;
    RunFixedRateLoop(&clock, loop, &simulation, &metrics, &stop);
  });
  const RealtimeReport realtime = ApplyRealtime(config.realtime, sim_thread.native_handle());
  for (const std::string& line : realtime.applied) spdlog::info("realtime: {}", line);
  for (const std::string& line : realtime.warnings) spdlog::warn("realtime: {}", line);

  // Signals: SIGINT/SIGTERM stop (forces ramp to zero, clients get goodbyes), SIGHUP reopens
  // the log file.
  asio::signal_set signals(io, SIGINT, SIGTERM, SIGHUP);
  SessionManager& sessions = network->sessions();
  std::function<void(const std::error_code&, int)> on_signal = [&](const std::error_code& error,
                                                                   int signal) {
    if (error) return;
    if (signal == SIGHUP) {
      ReopenLogFile(config.logging);
    } else if (sessions.shutdown_started_ns() == 0) {
      spdlog::info("signal {}: stopping", signal);
      sd_notify(0, "STOPPING=1");
      sessions.BeginShutdown(MonotonicNowNs());
    }
    signals.async_wait(on_signal);
  };
  signals.async_wait(on_signal);

  uint64_t watchdog_usec = 0;
  const bool watchdog = sd_watchdog_enabled(0, &watchdog_usec) > 0;
  int64_t last_watchdog_ns = 0, last_log_ns = MonotonicNowNs();
  LoopLogWindow window;
  network->Start([&](int64_t now_ns) {
    WriteLog(&sessions);
    const int64_t ticks = metrics.ticks_run.load(std::memory_order_relaxed);
    if (ticks != last_ticks) {
      last_ticks = ticks;
      last_tick_change_ns = now_ns;
    }
    if (watchdog && now_ns - last_tick_change_ns.load() < 1'000'000'000 &&
        now_ns - last_watchdog_ns > static_cast<int64_t>(watchdog_usec) * 500) {
      sd_notify(0, "WATCHDOG=1");
      last_watchdog_ns = now_ns;
    }
    if (now_ns - last_log_ns > static_cast<int64_t>(config.metrics.log_interval_s * 1e9)) {
      spdlog::info("{}", window.Line(metrics, sessions));
      last_log_ns = now_ns;
    }
    const int64_t shutdown_started_ns = sessions.shutdown_started_ns();
    if (shutdown_started_ns != 0 &&
        (sessions.shutdown_complete() || now_ns - shutdown_started_ns > kShutdownLimitNs)) {
      io.stop();
    }
  });
  std::thread http_thread;
  if (http) {
    http->Start();
    http_thread = std::thread([&] { http_io.run(); });
  }
  spdlog::info("listening on udp {}:{}{}", config.network.bind_address, network->port(),
               http ? ", metrics http 127.0.0.1:" + std::to_string(http->port()) : "");
  sd_notify(0, "READY=1");

  io.run();
  http_io.stop();  // (a /metrics waiting for the stopped network thread gives up within 1 s)
  if (http_thread.joinable()) http_thread.join();
  stop.store(true);
  sim_thread.join();
  WriteLog(&sessions);
  spdlog::info("stopped after {} ticks ({} missed); {} log lines dropped", metrics.ticks_run.load(),
               metrics.ticks_missed.load(), LogLinesDropped());
  StopLogging();
  return 0;
}

}  // namespace
}  // namespace hapfem::server

int main(int argc, char** argv) {
  hapfem::server::Flags flags;
  CLI::App app{"hapfemd: real-time soft-body simulation server for haptics and VR"};
  app.add_option("--config", flags.config, "daemon config file (TOML)")->capture_default_str();
  app.add_option("--bind", flags.overrides.bind_address,
                 "UDP address to bind (overrides network.bind_address)");
  app.add_option("--port", flags.overrides.port,
                 "UDP port (overrides network.port; 0: any free port)");
  app.add_option("--log-level", flags.overrides.log_level,
                 "trace, debug, info, warn, error, critical, off");
  app.add_flag("--check-config", flags.check_config,
               "check the config and build the scene, then exit (binds no port)");
  app.set_version_flag("--version", std::string("hapfemd ") + HAPFEM_VERSION);
  app.add_option("--replay", flags.replay.recording,
                 "replay a recording without a network, compare its forces, and exit");
  app.add_option("--replay-forces", flags.replay.forces_csv,
                 "with --replay: write the forces (CSV: tick, slot, N)");
  app.add_option("--replay-frames", flags.replay.frames_dir,
                 "with --replay: write the body as .vtu files into this folder");
  app.add_option("--replay-frames-every", flags.replay.frames_every_ticks,
                 "with --replay-frames: ticks between files")
      ->capture_default_str();
  app.add_flag("--replay-real-time", flags.replay.real_time,
               "with --replay: pace the ticks as recorded");
  CLI11_PARSE(app, argc, argv);
  if (!flags.replay.recording.empty()) return hapfem::server::RunReplay(flags.replay);
  return hapfem::server::Run(flags);
}
