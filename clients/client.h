#pragma once
// The client library: one session with hapfemd on a network thread of its own (docs/CLIENTS.md).
//
//   hapfem::client::ClientSettings settings;            // 127.0.0.1:47600, a haptic session
//   hapfem::client::Client client(settings);
//   if (!client.Connect()) { ... client.status().close_reason ... }
//   client.SendPose(pose);                               // any thread, e.g. the servo loop
//   if (auto model = client.contact_model()) { ... }     // the newest (latest-value polling)
//
// Everything the server sends is kept as its newest value and can be polled from any thread;
// the ConnectionEvents callbacks (set before Connect) run on the network thread as each
// datagram is handled, and may call the accessors. SendPose sends at once from the caller's
// thread (no queue between the device and the socket). Accessors take a lock that the network
// thread holds only while it handles one datagram or timer (microseconds, never across a wait).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "clients/connection.h"
#include "clients/udp_socket.h"

namespace hapfem::client {

/// Starting over when the session ends or the server falls silent (a server restart): a new
/// handshake, retried until Close(). Off: a closed session stays closed.
struct ReconnectSettings {
  bool enabled = false;
  int silence_ms = 500;  // connected, but nothing from the server for this long
  int retry_ms = 250;    // after a Reject or no answer, the wait before the next handshake
};

struct ClientSettings {
  std::string host = "127.0.0.1";
  uint16_t port = 47600;
  ConnectionSettings connection;
  ConnectionEvents events;
  ReconnectSettings reconnect;
};

/// A snapshot of the session.
struct ClientStatus {
  ConnectionState state = ConnectionState::kIdle;
  CloseReason close_reason = CloseReason::kNone;
  std::optional<protocol::Welcome> welcome;
  std::optional<protocol::Reject> reject;
  bool clock_valid = false;
  int64_t smoothed_rtt_ns = 0, min_rtt_ns = 0, clock_offset_ns = 0;  // offset: server - local
  ConnectionCounters counters;
  uint64_t frames_seen = 0;  // vertex frames the server sent (Connection::frames_seen)
  uint64_t reconnects = 0;   // new handshakes started by ReconnectSettings
};

/// The monotonic clock every time of the library is in (ns): poses, expiries, latencies.
int64_t NowNs();

/// The tools' --key-file: the server's pre-shared key into *key (ConnectionSettings::key, the
/// sealed mode); nothing for an empty path. @returns false with *error naming the file and
/// the problem.
bool UseKeyFile(const std::string& path, std::optional<protocol::Key>* key, std::string* error);

/// A complete vertex frame: its id (one more per frame sent) and the server tick it shows.
struct FrameStamp {
  uint32_t frame_id = 0;
  uint64_t sim_tick = 0;
};

class Client {
 public:
  /// @throws std::runtime_error if the host cannot be resolved.
  explicit Client(ClientSettings settings);
  ~Client();  // Close()
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// Starts the network thread and the handshake, and returns at once (status() follows it).
  /// Idempotent.
  void Start();
  /// Start(), then waits up to timeout_ms for the Welcome.
  /// @returns true once connected; false if rejected, unanswered or still waiting (status()).
  bool Connect(int timeout_ms = 6000);
  /// Says Goodbye (when connected), stops the network thread (and any reconnecting).
  /// Idempotent.
  void Close();

  /// Any thread. @returns the pose's Probe-channel sequence (0 if not connected).
  uint32_t SendPose(const protocol::ProbePose& pose);
  /// @returns the command's id (0 if not sent); its CommandResult comes to
  /// events.on_command_result and command_result().
  uint32_t SendCommand(wire::CommandKind kind, std::string_view argument = {});
  bool Subscribe(const std::vector<wire::StreamRate>& streams);

  std::optional<ContactSample> contact_model() const;
  std::optional<protocol::ProxyState> proxy_state() const;
  /// Every probe's newest proxy (those heard of in the last 200 ticks).
  std::vector<protocol::ProxyState> proxy_states() const;
  std::optional<protocol::Stats> stats() const;
  std::optional<SurfaceMesh> mesh() const;
  /// The result of the command with this id, once it came.
  std::optional<protocol::CommandResult> command_result(uint32_t command_id) const;
  /// Copies every surface vertex's newest position (3 floats each); returns the newest frame's
  /// id and server tick, or nullopt before any complete frame. Compare a frame with a contact
  /// model of the same tick (ContactModel::sim_tick): the body moves between ticks.
  std::optional<FrameStamp> CopyFrame(std::vector<float>* positions_m) const;
  /// The same into the caller's buffer, allocating nothing: sets *floats to the frame's size
  /// (3 per vertex) and copies only if it fits in positions_m.
  std::optional<FrameStamp> CopyFrame(std::span<float> positions_m, size_t* floats) const;
  ClientStatus status() const;

 private:
  void Run();
  std::unique_ptr<Connection> MakeConnection();
  // With reconnecting on: a new Connection, started, when the session ended for a reason a
  // new handshake can mend, or the server fell silent.
  void MaybeReconnect(int64_t now_ns);
  int64_t RetryDelayNs(CloseReason reason) const;  // before a closed connection starts over

  ClientSettings settings_;
  ConnectionEvents events_;  // the caller's, wrapped
  UdpSocket socket_;
  mutable std::recursive_mutex mutex_;  // the connection and what follows; callbacks re-enter
  std::unique_ptr<Connection> connection_;
  std::vector<protocol::CommandResult> results_;  // the last few
  std::condition_variable_any changed_;
  bool closing_ = false;
  uint64_t reconnects_ = 0;
  int64_t closed_seen_ns_ = 0;  // when MaybeReconnect first saw the connection closed
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace hapfem::client
