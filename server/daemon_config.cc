#include "server/daemon_config.h"

#include <asio/ip/address.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "solver/io/input_error.h"

namespace hapfem::server {
namespace {

using io::ConfigSection;

// Optional values with their allowed range; out of range names the key and the range.
void ReadInt(ConfigSection& s, std::string_view key, long long lo, long long hi, int* out) {
  if (std::optional<long long> v = s.Integer(key)) {
    if (*v < lo || *v > hi) {
      s.FailValue(key, std::to_string(*v),
                  "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    *out = static_cast<int>(*v);
  }
}
void ReadPort(ConfigSection& s, std::string_view key, uint16_t* out) {
  int port = *out;
  ReadInt(s, key, 0, 65535, &port);
  *out = static_cast<uint16_t>(port);
}
void ReadReal(ConfigSection& s, std::string_view key, double lo, double hi, double* out) {
  if (std::optional<double> v = s.Real(key)) {
    if (!(*v >= lo && *v <= hi)) {  // NaN fails
      std::ostringstream value, range;
      value << *v;
      range << "in [" << lo << ", " << hi << "]";
      s.FailValue(key, value.str(), range.str());
    }
    *out = *v;
  }
}
void ReadPath(ConfigSection& s, std::string_view key, const std::filesystem::path& base_dir,
              std::filesystem::path* out) {
  if (std::optional<std::string> v = s.String(key)) *out = v->empty() ? "" : base_dir / *v;
}

// Sets the address if it is allowed: null, or what is allowed. Only loopback without a key:
// anything else is reachable by others, who must not get in (docs/OPERATIONS.md).
const char* SetBindAddress(const std::string& address, bool sealed, NetworkSettings* network) {
  const bool loopback = address == "127.0.0.1" || address == "::1" || address == "localhost";
  if (!loopback && !sealed) {
    return "loopback (127.0.0.1 or ::1) unless security.key_file is set: other addresses need "
           "the sealed mode";
  }
  std::error_code error;
  if (!loopback) asio::ip::make_address(address, error);
  if (error) return "an IPv4 or IPv6 address";
  network->bind_address = address == "localhost" ? "127.0.0.1" : address;
  return nullptr;
}

const char* AuthorityKey(wire::Role role) {
  switch (role) {
    case wire::Role::Haptic:
      return "haptic";
    case wire::Role::Viewer:
      return "viewer";
    case wire::Role::Observer:
      return "observer";
    case wire::Role::LoadTest:
      return "load_test";
  }
  return "";
}

// A key file named by `key` of section s (relative to base_dir), or nothing when absent.
std::optional<protocol::Key> ReadKeyFileAt(ConfigSection& s, std::string_view key,
                                           const std::filesystem::path& base_dir) {
  std::filesystem::path file;
  ReadPath(s, key, base_dir, &file);
  if (file.empty()) return std::nullopt;
  std::string error;
  std::optional<protocol::Key> k = protocol::ReadKeyFile(file, &error);
  if (!k) s.Fail(key, error);
  return k;
}

// The commands a list names (Reset, LoadScene, ...), one bit each.
uint32_t ReadCommandList(ConfigSection& s, std::string_view key,
                         const std::vector<std::string>& names) {
  uint32_t granted = 0;
  for (const std::string& name : names) {
    const std::optional<wire::CommandKind> kind = CommandKindNamed(name);
    if (!kind) {
      s.FailValue(key, "\"" + name + "\"",
                  "a list of Reset, Pause, Resume, StartRecording, StopRecording, LoadScene, "
                  "InjectStall, InjectNaN");
    }
    granted |= AuthoritySettings::Bit(*kind);
  }
  return granted;
}

// [[security.client]]: name, key_file, roles, commands (docs/OPERATIONS.md "Credentials").
ClientCredential ReadClient(ConfigSection& s, const std::filesystem::path& base_dir) {
  ClientCredential c;
  const std::optional<std::string> name = s.String("name");
  if (!name || name->empty() || name->size() > 64) s.Fail("name", "a client's name: 1 to 64 bytes");
  c.name = *name;
  const std::optional<protocol::Key> key = ReadKeyFileAt(s, "key_file", base_dir);
  if (!key) s.Fail("key_file", "a client needs its key file (64 hexadecimal digits)");
  c.key = *key;
  const std::optional<std::vector<std::string>> roles = s.StringList("roles");
  for (const std::string& role : roles.value_or(std::vector<std::string>{})) {
    bool known = false;
    for (const wire::Role r : wire::EnumValuesRole()) {
      if (role == AuthorityKey(r)) {
        c.roles |= uint32_t{1} << static_cast<unsigned>(r);
        known = true;
      }
    }
    if (!known)
      s.FailValue("roles", "\"" + role + "\"", "a list of haptic, viewer, observer, load_test");
  }
  if (c.roles == 0)
    s.Fail("roles", "a client needs at least one role (haptic, viewer, observer, load_test)");
  if (auto names = s.StringList("commands")) c.commands = ReadCommandList(s, "commands", *names);
  s.Finish();
  return c;
}

void ReadSecurity(ConfigSection& root, DaemonConfig* c, const std::filesystem::path& base_dir) {
  std::optional<ConfigSection> s = root.Section("security");
  if (!s) return;
  c->key = ReadKeyFileAt(*s, "key_file", base_dir);
  std::vector<uint64_t> key_ids;
  if (c->key) key_ids.push_back(protocol::KeyId(*c->key));
  for (ConfigSection& client : s->SectionList("client")) {
    ClientCredential credential = ReadClient(client, base_dir);
    for (const ClientCredential& other : c->clients) {
      if (other.name == credential.name)
        client.Fail("name", "\"" + credential.name + "\" names another client too");
    }
    const uint64_t id = protocol::KeyId(credential.key);
    if (std::find(key_ids.begin(), key_ids.end(), id) != key_ids.end())
      client.Fail("key_file",
                  "the same key as another client's or security.key_file: each client needs a key "
                  "of its own");
    key_ids.push_back(id);
    c->clients.push_back(std::move(credential));
  }
  ReadReal(*s, "hello_freshness_s", 1, 3600, &c->hello_freshness_s);
  s->Finish();
}
const char* LogLevelProblem(const std::string& level) {
  for (const char* l : {"trace", "debug", "info", "warn", "error", "critical", "off"})
    if (level == l) return nullptr;
  return "trace, debug, info, warn, error, critical or off";
}

void ReadNetwork(ConfigSection& root, DaemonConfig* c) {
  std::optional<ConfigSection> s = root.Section("network");
  if (!s) return;
  if (auto address = s->String("bind_address")) {
    if (const char* problem = SetBindAddress(*address, c->sealed(), &c->network))
      s->FailValue("bind_address", "\"" + *address + "\"", problem);
  }
  ReadPort(*s, "port", &c->network.port);
  ReadInt(*s, "socket_buffer_bytes", 65536, 1 << 28, &c->network.socket_buffer_bytes);
  s->Finish();
}

void ReadSessions(ConfigSection& root, DaemonConfig* c) {
  std::optional<ConfigSection> s = root.Section("sessions");
  if (!s) return;
  SessionSettings& o = c->sessions;
  ReadInt(*s, "max_sessions", 1, 1024, &o.max_sessions);
  ReadInt(*s, "max_haptic_sessions", 0, kMaxProbes, &o.max_haptic_sessions);
  ReadInt(*s, "max_sessions_per_address", 1, 1024, &o.max_sessions_per_address);
  ReadInt(*s, "probe_idle_ms", 100, 600000, &o.probe_idle_ms);
  ReadInt(*s, "max_pending_handshakes", 1, 65536, &o.max_pending_handshakes);
  ReadReal(*s, "source_handshakes_per_s", 0.1, 1000, &o.source_handshakes_per_s);
  ReadReal(*s, "source_packets_per_s", 10, 1e6, &o.source_packets_per_s);
  ReadReal(*s, "session_packets_per_s", 10, 1e6, &o.session_packets_per_s);
  ReadReal(*s, "session_bytes_per_s", 1e4, 1e9, &o.session_bytes_per_s);
  ReadInt(*s, "cookie_lifetime_ms", 500, 60000, &o.cookie_lifetime_ms);
  ReadInt(*s, "ping_interval_ms", 10, 60000, &o.ping_interval_ms);
  ReadInt(*s, "warn_after_ms", 10, 600000, &o.warn_after_ms);
  ReadInt(*s, "drop_after_ms", 10, 600000, &o.drop_after_ms);
  if (auto name = s->String("server_name")) {
    if (name->size() > 64) s->Fail("server_name", "longer than 64 bytes");
    o.server_name = *name;
  }
  if (o.warn_after_ms > o.drop_after_ms) {
    s->Fail("warn_after_ms", "must not exceed sessions.drop_after_ms");
  }
  s->Finish();
}

// [authority]: per role, the list of commands it may send ("Reset", "LoadScene", ...).
void ReadAuthority(ConfigSection& root, DaemonConfig* c) {
  std::optional<ConfigSection> s = root.Section("authority");
  if (!s) return;
  AuthoritySettings& a = c->authority;
  for (const wire::Role role : wire::EnumValuesRole()) {
    const char* key = AuthorityKey(role);
    const std::optional<std::vector<std::string>> names = s->StringList(key);
    if (!names) continue;
    a.granted[static_cast<size_t>(role)] = ReadCommandList(*s, key, *names);
  }
  ReadReal(*s, "commands_per_s", 0.01, 1000, &a.commands_per_s);
  ReadReal(*s, "commands_burst", 1, 1000, &a.commands_burst);
  s->Finish();
}

void ReadLoopAndHaptics(ConfigSection& root, DaemonConfig* c) {
  if (std::optional<ConfigSection> s = root.Section("loop")) {
    ReadReal(*s, "tick_rate_hz", 10, 10000, &c->tick_rate_hz);
    ReadInt(*s, "late_threshold_us", 0, 1000000, &c->late_threshold_us);
    s->Finish();
  }
  if (std::optional<ConfigSection> s = root.Section("probe")) {
    if (auto shape = s->String("shape")) {
      if (*shape != "sphere" && *shape != "capsule") {
        s->FailValue("shape", "\"" + *shape + "\"", "\"sphere\" or \"capsule\"");
      }
      c->probe.tool.shape = *shape == "sphere" ? ToolShape::kSphere : ToolShape::kCapsule;
    }
    ReadReal(*s, "radius_m", 1e-4, 1.0, &c->probe.tool.radius_m);
    ReadReal(*s, "length_m", 0, 10.0, &c->probe.tool.length_m);
    ReadReal(*s, "coupling_stiffness_n_per_m", 1.0, 1e6, &c->probe.coupling.stiffness_n_per_m);
    ReadReal(*s, "coupling_damping_n_s_per_m", 0, 1e4, &c->probe.coupling.damping_n_s_per_m);
    ReadInt(*s, "pose_timeout_ms", 1, 10000, &c->probe.pose_timeout_ms);
    ReadInt(*s, "model_valid_for_ms", 1, 1000, &c->probe.model_valid_for_ms);
    if (c->probe.tool.shape == ToolShape::kSphere) c->probe.tool.length_m = 0.0;
    s->Finish();
  }
  if (std::optional<ConfigSection> s = root.Section("contact")) {
    ReadReal(*s, "friction", 0, 10.0, &c->contact.friction);
    ReadReal(*s, "margin_m", 1e-5, 1.0, &c->contact.margin_m);
    ReadReal(*s, "gap_tolerance_m", 1e-10, 1e-3, &c->contact.gap_tolerance_m);
    ReadInt(*s, "max_contacts", 1, 1024, &c->contact.max_contacts);
    ReadInt(*s, "solver_iterations", 1, 1000, &c->contact.solver_iterations);
    ReadInt(*s, "fills_per_step", 1, 1000, &c->contact.fills_per_step);
    ReadInt(*s, "cache_nodes", 1, 1000000, &c->contact.cache_nodes);
    ReadReal(*s, "grasp_release_n", 1e-3, 1000, &c->contact.grasp_release_n);
    s->Finish();
  }
  if (std::optional<ConfigSection> s = root.Section("force")) {
    ReadInt(*s, "hold_ticks", 0, 100000, &c->force.hold_ticks);
    ReadInt(*s, "ramp_ticks", 1, 100000, &c->force.ramp_ticks);
    ReadReal(*s, "max_force_n", 0, 1e4, &c->force.max_force_n);
    ReadReal(*s, "max_change_n_per_tick", 1e-6, 1e4, &c->force.max_change_n);
    ReadReal(*s, "arm_below_n", 0, 1e4, &c->force.arm_below_n);
    ReadInt(*s, "arm_ticks", 0, 100000, &c->force.arm_ticks);
    s->Finish();
  }
  if (std::optional<ConfigSection> s = root.Section("frames")) {
    ReadReal(*s, "max_rate_hz", 1, 1000, &c->frames.max_rate_hz);
    if (auto encoding = s->String("encoding")) {
      if (*encoding != "quantized16" && *encoding != "float32") {
        s->FailValue("encoding", "\"" + *encoding + "\"", "\"quantized16\" or \"float32\"");
      }
      c->frames.quantized = *encoding == "quantized16";
    }
    ReadInt(*s, "max_chunks_per_tick", 1, 4096, &c->frames.max_chunks_per_tick);
    s->Finish();
  }
}

void ReadOperations(ConfigSection& root, const std::filesystem::path& base_dir, DaemonConfig* c) {
  if (std::optional<ConfigSection> s = root.Section("metrics")) {
    if (auto http = s->Boolean("http")) c->metrics.http = *http;
    ReadPort(*s, "http_port", &c->metrics.http_port);
    ReadReal(*s, "log_interval_s", 0.1, 3600, &c->metrics.log_interval_s);
    s->Finish();
  }
  if (std::optional<ConfigSection> s = root.Section("logging")) {
    if (auto level = s->String("level")) {
      if (const char* problem = LogLevelProblem(*level))
        s->FailValue("level", "\"" + *level + "\"", problem);
      c->logging.level = *level;
    }
    ReadPath(*s, "file", base_dir, &c->logging.file);
    ReadInt(*s, "max_file_bytes", 4096, 1 << 30, &c->logging.max_file_bytes);
    ReadInt(*s, "max_files", 1, 100, &c->logging.max_files);
    ReadInt(*s, "queue_lines", 16, 1 << 20, &c->logging.queue_lines);
    s->Finish();
  }
  if (std::optional<ConfigSection> s = root.Section("realtime")) {
    ReadInt(*s, "fifo_priority", 0, 99, &c->realtime.fifo_priority);
    ReadInt(*s, "cpu", -1, 4095, &c->realtime.cpu);
    if (auto lock = s->Boolean("lock_memory")) c->realtime.lock_memory = *lock;
    s->Finish();
  }
  if (std::optional<ConfigSection> s = root.Section("recording")) {
    ReadPath(*s, "directory", base_dir, &c->recording.directory);
    if (auto file = s->String("record_at_start")) c->recording.record_at_start = *file;
    if (std::optional<long long> v = s->Integer("max_bytes")) {
      if (*v < 4096 || *v > (1ll << 40))
        s->FailValue("max_bytes", std::to_string(*v), "in [4096, 2^40]");
      c->recording.max_bytes = static_cast<uint64_t>(*v);
    }
    ReadReal(*s, "max_duration_s", 1, 7 * 86400, &c->recording.max_duration_s);
    s->Finish();
  }
  if (std::optional<ConfigSection> s = root.Section("scenes")) {
    ReadPath(*s, "directory", base_dir, &c->scene_directory);
    s->Finish();
  }
  if (std::optional<ConfigSection> s = root.Section("testing")) {
    if (auto on = s->Boolean("fault_injection")) c->fault_injection = *on;
    s->Finish();
  }
}

}  // namespace

DaemonConfig ParseDaemonConfig(std::string_view toml_text, const std::string& source,
                               const std::filesystem::path& base_dir) {
  io::ConfigDocument document(toml_text, source);
  ConfigSection root(&document);
  DaemonConfig c;
  c.source = source;
  c.text = std::string(toml_text);
  c.recording.directory = base_dir / c.recording.directory;
  c.scene_directory = base_dir;
  ReadSecurity(root, &c, base_dir);  // first: the bind address depends on it
  ReadNetwork(root, &c);
  ReadSessions(root, &c);
  ReadAuthority(root, &c);
  ReadLoopAndHaptics(root, &c);
  ReadOperations(root, base_dir, &c);
  c.scene = io::ReadSceneSections(&root, source, base_dir);
  root.Finish();
  io::FinishSceneConfig(document, &c.scene);
  c.scene.text = c.text;
  return c;
}

std::optional<std::string> FileNameProblem(const std::string& name, const std::string& folder) {
  const std::filesystem::path path(name);
  if (!name.empty() && !path.has_parent_path() && !path.is_absolute() && name != "." &&
      name != "..") {
    return std::nullopt;
  }
  return "\"" + name + "\": give a file name in the " + folder + " directory, without folders";
}

void CheckSceneForDaemon(const io::SceneConfig& scene, double tick_rate_hz) {
  if (scene.method != io::SolverMethod::kGrouped) {
    io::ThrowInputError(scene.source, scene.key_lines.LineOf("solver.method"),
                        "solver.method: hapfemd runs the grouped solver only");
  }
  const double dt = scene.grouped.timestep_s;
  if (std::abs(dt * tick_rate_hz - 1.0) > 1e-9) {
    std::ostringstream m;
    m << "time.timestep_s = " << dt
      << ": must be one tick, 1 / loop.tick_rate_hz = " << 1.0 / tick_rate_hz
      << " s, for the body to move in real time";
    io::ThrowInputError(scene.source, scene.key_lines.LineOf("time.timestep_s"), m.str());
  }
}

void ApplyOverrides(const DaemonOverrides& o, DaemonConfig* c) {
  if (o.bind_address) {
    if (const char* problem = SetBindAddress(*o.bind_address, c->sealed(), &c->network))
      throw io::InputError("--bind " + *o.bind_address + ": must be " + problem);
  }
  if (o.port) c->network.port = *o.port;
  if (o.log_level) {
    if (const char* problem = LogLevelProblem(*o.log_level))
      throw io::InputError("--log-level " + *o.log_level + ": must be " + problem);
    c->logging.level = *o.log_level;
  }
}

DaemonConfig ReadDaemonConfig(const std::filesystem::path& path) {
  return ParseDaemonConfig(io::ReadWholeFile(path, "config file", io::kMaxConfigFileBytes),
                           path.string(), path.parent_path());
}

}  // namespace hapfem::server
