#pragma once
// The daemon's config file (configs/default.toml; docs/CONFIG.md "Daemon"): the server's own
// sections and, in the same file, the scene it starts with (the scene file's sections). Every
// key carries its unit; every value is checked here, before any socket opens, and an error
// names the file, the line and the key.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "protocol/sealing.h"
#include "server/command_authority.h"
#include "server/force_guard.h"
#include "server/key_ring.h"
#include "server/sim_types.h"
#include "solver/io/scene.h"
#include "solver/proxy_contact.h"

namespace hapfem::server {

struct NetworkSettings {
  std::string bind_address = "127.0.0.1";  // loopback only until the authenticated mode
  uint16_t port = 47600;                   // UDP; 0: any free port (logged)
  int socket_buffer_bytes = 4 << 20;       // SO_RCVBUF / SO_SNDBUF requested
};

struct SessionSettings {
  int max_sessions = 16;
  int max_haptic_sessions = 4;          // <= kMaxProbes
  int max_sessions_per_address = 8;     // sessions from one source address at once
  int probe_idle_ms = 5000;             // a probe's session sending no pose this long is dropped
  int max_pending_handshakes = 4096;    // challenges within a cookie lifetime, in total
  double source_handshakes_per_s = 4;   // Hellos and Rejects answered per source address and
                                        // port (burst: 2 s of it)
  double source_packets_per_s = 4000;   // datagrams not of a session, per source address (burst:
                                        // 1/4 s of it)
  double session_packets_per_s = 4000;  // each session's authenticated datagrams (burst: 1/4 s)
  double session_bytes_per_s = 4e6;     // frames and mesh chunks to each session (burst: 1/4 s)
  int cookie_lifetime_ms = 5000;
  int ping_interval_ms = 1000;
  int warn_after_ms = 3000;
  int drop_after_ms = 10000;
  std::string server_name = "hapfemd";
};

struct ProbeSettings {
  ProbeTool tool{ToolShape::kSphere, 0.02, 0.0};  // every probe's tool
  ProbeCoupling coupling{2000.0, 0.0};  // the server's gains; each device's limits apply too
  int pose_timeout_ms = 50;             // no newer pose for this long: hold, then ramp to zero
  int model_valid_for_ms = 5;           // of each contact model
};

struct FrameSettings {
  double max_rate_hz = 120.0;    // surface snapshots for viewers (granted rates are capped by it)
  bool quantized = true;         // Quantized16 (6 B per vertex) or Float32 (12 B)
  int max_chunks_per_tick = 64;  // mesh and frame datagrams per session per tick, at most
};

struct MetricsSettings {
  bool http = true;            // serve Prometheus /metrics and /healthz on 127.0.0.1
  uint16_t http_port = 47601;  // TCP; 0: any free port (logged)
  double log_interval_s = 5.0;
};

struct LoggingSettings {
  std::string level = "info";  // trace, debug, info, warn, error, critical, off
  std::filesystem::path file;  // rotating log file; empty: console only
  int max_file_bytes = 10 << 20;
  int max_files = 3;
  int queue_lines = 8192;  // lines waiting for the logging thread; beyond, the oldest are dropped
};

struct RealtimeSettings {
  int fifo_priority = 0;     // SCHED_FIFO priority of the simulation thread, 1..99; 0: off
  int cpu = -1;              // CPU to pin the simulation thread to; -1: off
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE)
};

struct RecordingSettings {
  std::filesystem::path directory = "recordings";  // StartRecording names files in it
  std::string record_at_start;        // file name: record from the first tick; empty: on command
  uint64_t max_bytes = 512ull << 20;  // a recording stops when it would grow beyond
  double max_duration_s = 3600;       // and after this long
};

struct DaemonConfig {
  std::string source;  // the config file, for messages
  NetworkSettings network;
  SessionSettings sessions;
  AuthoritySettings authority;
  double tick_rate_hz = 1000.0;
  int late_threshold_us = 250;  // a tick starting later than this after its deadline is late
  ProbeSettings probe;
  ContactSettings contact;
  ForceGuardSettings force;
  FrameSettings frames;
  MetricsSettings metrics;
  LoggingSettings logging;
  RealtimeSettings realtime;
  RecordingSettings recording;
  std::filesystem::path scene_directory;  // LoadScene finds scene files here
  bool fault_injection = false;           // [testing]: InjectStall / InjectNaN commands accepted
  std::optional<protocol::Key> key;       // [security] key_file: the sealed mode's shared key
  std::vector<ClientCredential> clients;  // [[security.client]]: a key of each client's own
  double hello_freshness_s = 30;          // [security]: a sealed Hello's clock within this
  io::SceneConfig scene;                  // the scene it starts with
  std::string text;                       // the whole file, as read (recordings keep it)

  /// The sealed mode: a shared key or a client's own.
  bool sealed() const { return key.has_value() || !clients.empty(); }
};

/// Parses a daemon config. @param base_dir resolves relative paths (the file's folder). The
/// scene's fit for the daemon is checked when it is built (SceneLoader::Build).
/// @throws io::InputError "source:line: key: what is wrong".
DaemonConfig ParseDaemonConfig(std::string_view toml_text, const std::string& source,
                               const std::filesystem::path& base_dir);
DaemonConfig ReadDaemonConfig(const std::filesystem::path& path);

/// Null if `name` is a plain file name (no folders, not "." or ".."), as the LoadScene and
/// StartRecording commands must give one; else the error, naming it and `folder` ("scene").
std::optional<std::string> FileNameProblem(const std::string& name, const std::string& folder);

/// A scene the daemon can run at tick_rate_hz: the grouped solver, and a time step of one tick
/// (so that the body moves in real time). @throws io::InputError naming the key.
void CheckSceneForDaemon(const io::SceneConfig& scene, double tick_rate_hz);

/// Command-line values that replace the config's (hapfemd --bind, --port, --log-level).
struct DaemonOverrides {
  std::optional<std::string> bind_address;
  std::optional<uint16_t> port;
  std::optional<std::string> log_level;
};
/// Checks them as the config's keys are checked. @throws io::InputError naming the flag.
void ApplyOverrides(const DaemonOverrides& overrides, DaemonConfig* config);

}  // namespace hapfem::server
