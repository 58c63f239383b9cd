// hapfem-load: a scripted load on hapfemd, with figures, JSON, thresholds and a plot
// (docs/CLIENTS.md). Loopback only; bounded in sessions (64) and time (600 s).
//   hapfem-load --port 47600 --haptic 2 --viewers 2 --duration 10 --motion circle
//               --json load.json --plot load.png --max-latency-p99-ms 5 --max-loss 0.01
// Exit status: 0 the run met every threshold given, 3 it did not, 2 bad flags or set-up.

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <CLI/CLI.hpp>

#include "clients/client.h"
#include "clients/load/load_report.h"
#include "clients/load/load_run.h"
#include "clients/probe_motion.h"

namespace {

// plot_load.py, found from where this program is: beside it in the build tree (CMake copies it
// there), in the data folder when installed (HAPFEM_LOAD_DATA_FROM_BIN: the data folder
// relative to the program's). Empty if neither holds it.
std::filesystem::path PlotScript() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return {};
  for (const std::filesystem::path& candidate :
       {self.parent_path() / HAPFEM_LOAD_DATA_FROM_BIN / "plot_load.py",
        self.parent_path() / "plot_load.py"}) {
    if (std::filesystem::is_regular_file(candidate, error)) return candidate;
  }
  return {};
}

void PrintProgress(const hapfem::client::LoadProgress& p) {
  std::fprintf(stderr,
               "hapfem-load: %.0f/%.0f s, %d/%d sessions up, %llu poses answered (p99 %.2f ms in "
               "the last window), %llu frames\n",
               p.elapsed_s, p.duration_s, p.connected, p.sessions,
               static_cast<unsigned long long>(p.poses_answered), p.latency_p99_ms,
               static_cast<unsigned long long>(p.frames_completed));
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hapfem::client;
  LoadSettings s;
  LoadThresholds t;
  std::string json_path, plot_path, centre;
  CLI::App app{"hapfem-load: a scripted load on hapfemd, measured (docs/CLIENTS.md)"};
  app.add_option("--host", s.host, "server (loopback only; default 127.0.0.1)");
  app.add_option("--port", s.port, "server UDP port (default 47600)");
  app.add_option("--http-port", s.http_port, "server metrics port, 0: do not read (default 47601)");
  std::string key_file;
  app.add_option("--key-file", key_file,
                 "the server's pre-shared key (security.key_file): the sealed mode");
  app.add_option("--haptic", s.haptic, "haptic sessions (default 1)")->check(CLI::Range(0, 64));
  app.add_option("--viewers", s.viewers, "viewer sessions (default 0)")->check(CLI::Range(0, 64));
  app.add_option("--observers", s.observers, "observer sessions (default 0)")
      ->check(CLI::Range(0, 64));
  app.add_option("--pose-rate", s.pose_rate_hz, "poses per second per haptic session (1000)");
  app.add_option("--frame-rate", s.frame_rate_hz, "vertex frames asked per viewer, Hz (60)");
  app.add_option("--stats-rate", s.stats_rate_hz, "server stats asked per session, Hz (10)");
  app.add_option("--duration", s.duration_s, "seconds of load (default 5, at most 600)");
  app.add_option("--motion", s.motion.kind, "static, poke, circle, walk or replay (poke)");
  app.add_option("--centre", centre, "x,y,z of the motion's centre, m (0.2,0,0.07)");
  app.add_option("--depth", s.motion.depth_m, "how far below the centre it presses, m (0.01)");
  app.add_option("--radius", s.motion.radius_m, "circle / walk radius, m (0.03)");
  app.add_option("--period", s.motion.period_s, "poke / circle period, s (2)");
  app.add_option("--speed", s.motion.speed_m_per_s, "walk speed, m/s (0.05)");
  app.add_option("--replay", s.motion.replay_file, "pose file for --motion replay");
  app.add_option("--spacing", s.spacing_m, "haptic probes side by side along x, m (0.05)");
  app.add_option("--window", s.window_s, "time-series resolution, s (0.1)");
  app.add_option("--json", json_path, "write the figures as JSON here");
  app.add_option("--plot", plot_path, "write a PNG of latency and jitter over time here");
  std::string progress = "auto";
  app.add_option("--progress", progress,
                 "a line a second on stderr: auto (when stderr is a terminal), on or off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_option("--max-loss", t.max_loss, "fail above this loss of contact models or chunks");
  app.add_option("--max-latency-p99-ms", t.max_latency_p99_ms, "fail above this p99, ms");
  app.add_option("--max-latency-p999-ms", t.max_latency_p999_ms, "fail above this p99.9, ms");
  app.add_option("--min-frame-completeness", t.min_frame_completeness,
                 "fail below this fraction of frames complete");
  app.add_option("--min-frame-rate", t.min_frame_rate_hz, "fail below this frame rate, Hz");
  app.add_option("--max-missed-ticks", t.max_missed_ticks,
                 "fail above this fraction of the server's ticks missed");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (std::string error; !UseKeyFile(key_file, &s.key, &error)) {
    std::fprintf(stderr, "hapfem-load: --key-file %s\n", error.c_str());
    return 2;
  }
  if (!centre.empty()) {
    const std::optional<Eigen::Vector3d> point = ParsePoint(centre);
    if (!point) {
      std::fprintf(stderr, "hapfem-load: --centre %s: must be x,y,z in metres\n", centre.c_str());
      return 2;
    }
    s.motion.centre_m = *point;
  }
  if (progress == "on" || (progress == "auto" && isatty(STDERR_FILENO)))
    s.on_progress = PrintProgress;
  LoadResult result;
  try {
    result = RunLoad(s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hapfem-load: %s\n", e.what());
    return 2;
  }
  const LoadFigures figures = Summarise(result);
  const std::vector<std::string> violations = Violations(figures, t);
  std::fputs(SummaryText(result, figures).c_str(), stdout);
  for (const std::string& v : violations) std::printf("THRESHOLD NOT MET: %s\n", v.c_str());
  const std::string json = Json(result, figures, violations);
  if (!json_path.empty()) std::ofstream(json_path) << json;
  if (!plot_path.empty()) {
    // The plot is drawn by Debian's matplotlib from the JSON.
    std::string data = json_path;
    if (data.empty()) {
      data = plot_path + ".json";
      std::ofstream(data) << json;
    }
    const std::filesystem::path script = PlotScript();
    const std::string command =
        "/usr/bin/python3 '" + script.string() + "' '" + data + "' '" + plot_path + "'";
    if (script.empty()) {
      std::fprintf(stderr, "hapfem-load: no plot: plot_load.py is not installed beside me\n");
    } else if (std::system(command.c_str()) != 0) {
      std::fprintf(stderr, "hapfem-load: the plot failed (%s)\n", command.c_str());
    }
  }
  return violations.empty() ? 0 : 3;
}
