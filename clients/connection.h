#pragma once
// One client session of the hapfem protocol, without sockets or threads (docs/PROTOCOL.md
// sections 3-6): the handshake (Hello retried every 250 ms, Connect until the Welcome), the
// envelope (sequences per channel, echo fields, control_ack), reliable Control delivery
// (protocol::ControlSender / ControlReceiver), Ping when idle and the drop timeout, mesh
// download with selective repeat, vertex-frame reassembly, clock sync and the latest value of
// every stream. The caller feeds it received datagrams and the time, and gives it a way to
// send; `Client` (client.h) runs one on its own thread over UDP, `hapfem-load` runs many on one.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "protocol/chunking.h"
#include "protocol/clock_sync.h"
#include "protocol/codec.h"
#include "protocol/control_channel.h"
#include "protocol/messages.h"
#include "protocol/sealing.h"

namespace hapfem::client {

struct ConnectionSettings {
  wire::Role role = wire::Role::Haptic;
  std::string client_name = "hapfem-client";
  /// A haptic client must give its device's limits (the server clamps to them).
  wire::DeviceLimits device_limits{3.3f, 400.0f, 2.0f};
  /// Requested streams (the Welcome says what was granted).
  std::vector<wire::StreamRate> streams;
  /// Download the mesh (rest positions, triangles and the visual surface's parts) after the
  /// Welcome.
  bool fetch_mesh = false;
  int hello_interval_ms = 250;
  int hello_attempts = 20;
  /// The server's pre-shared key (protocol::ReadKeyFile): the sealed mode, every datagram an
  /// AEAD box (docs/PROTOCOL.md section 11). None: the plain protocol.
  std::optional<protocol::Key> key;
};

enum class ConnectionState {
  kIdle,         // nothing sent yet
  kHelloSent,    // waiting for the Challenge
  kConnectSent,  // waiting for the Welcome
  kConnected,
  kClosed,  // see close_reason()
};
const char* ToString(ConnectionState state);

/// Why a connection ended.
enum class CloseReason {
  kNone,
  kRejected,       // the server sent Reject (reject() says why)
  kNoAnswer,       // no Challenge or Welcome after every attempt
  kTimeout,        // nothing from the server for drop_after_ms
  kControlLost,    // a reliable Control datagram ran out of retransmissions
  kServerGoodbye,  // the server said Goodbye (server_goodbye() says why)
  kClientGoodbye,  // Close() was called
};
const char* ToString(CloseReason reason);

/// The newest contact model, with its times on the local clock.
struct ContactSample {
  protocol::ContactModel model;
  int64_t received_ns = 0;
  int64_t expires_ns = 0;  // server send time mapped to the local clock + valid_for_ns
  uint32_t sequence = 0;   // its Contact-channel sequence
};

/// The mesh: the frame vertices at rest (3 floats per vertex, m) and the surface triangles (3
/// indices each, counter-clockwise seen from outside); and the visual surface's parts, when the
/// scene has one (docs/PROTOCOL.md section 6; visual_surface.h rebuilds it from the frames).
struct SurfaceMesh {
  uint32_t mesh_version = 0;
  std::vector<float> rest_positions_m;
  std::vector<uint32_t> triangles;
  wire::FrameLayout frame_layout = wire::FrameLayout::Surface;
  std::vector<uint32_t> visual_triangles;  // BoundNodes: 3 visual-vertex indices each
  std::vector<uint32_t> binding_indices;   // BoundNodes: 4 frame vertices per visual vertex
  std::vector<float> binding_weights;      // BoundNodes: their 4 weights
  std::vector<float> visual_normals;       // 3 per visual vertex, unit, at rest
  std::vector<float> visual_tex_coords;    // 2 per visual vertex; empty when the scene has none
};

/// Datagrams of one server-to-client channel: counted, lost (gaps in the sequence) and
/// reordered (older than the newest received).
struct ChannelCounts {
  uint64_t received = 0, lost = 0, reordered = 0;
  uint32_t newest = 0;
};

struct ConnectionCounters {
  uint64_t datagrams_sent = 0, datagrams_received = 0, bytes_sent = 0, bytes_received = 0;
  uint64_t undecodable = 0;  // received datagrams the codec refused
  uint64_t poses_sent = 0;
  std::array<ChannelCounts, wire::kChannelCount> channels{};  // by wire::Channel
  uint64_t frames_completed = 0;  // vertex frames whose every vertex arrived
  uint64_t frame_chunks_applied = 0, frame_chunks_stale = 0, frame_chunks_duplicate = 0;
  uint64_t frames_replaced_incomplete = 0;
  uint64_t missing_chunk_requests = 0;
  uint64_t control_retransmissions = 0;
  uint64_t errors_received = 0;  // Error messages from the server
  uint64_t unauthenticated = 0;  // sealed mode: datagrams that did not open (or were replayed)
};

/// Called on the thread that drives the connection.
struct ConnectionEvents {
  std::function<void(ConnectionState)> on_state;
  std::function<void(const ContactSample&)> on_contact_model;
  /// The first contact model computed at a pose we sent: its sequence and the time from
  /// sending the pose to receiving the model, ns.
  std::function<void(uint32_t pose_sequence, int64_t latency_ns)> on_pose_answered;
  std::function<void(const protocol::ProxyState&)> on_proxy_state;
  std::function<void(const protocol::Stats&)> on_stats;
  /// A vertex frame completed: every surface vertex's position, 3 floats each, m.
  std::function<void(uint32_t frame_id, uint64_t sim_tick, std::span<const float> positions)>
      on_frame;
  std::function<void(const SurfaceMesh&)> on_mesh;
  std::function<void(const protocol::CommandResult&)> on_command_result;
};

class Connection {
 public:
  /// Sends one datagram; returns false if it could not be sent.
  using Send = std::function<bool(std::span<const uint8_t>)>;

  Connection(ConnectionSettings settings, ConnectionEvents events, Send send);
  ~Connection();

  /// Sends the Hello. `now_ns`: the caller's monotonic clock, here and below.
  void Start(int64_t now_ns);
  /// A datagram from the server.
  void Receive(std::span<const uint8_t> bytes, int64_t now_ns);
  /// Timers: Hello and Control retransmission, acknowledgements, Ping, missing mesh chunks,
  /// the drop timeout, the Goodbyes. Call at least every few milliseconds.
  void Poll(int64_t now_ns);
  /// When Poll has something to do next (at most 5 ms ahead).
  int64_t next_poll_ns() const;

  /// Sends a probe pose on the Probe channel; returns its sequence (0 if not connected).
  uint32_t SendPose(const protocol::ProbePose& pose, int64_t now_ns);
  /// Sends a Command (reliable); returns its command_id (0 if not connected or the window of
  /// unacknowledged Control datagrams is full).
  uint32_t SendCommand(wire::CommandKind kind, std::string_view argument, int64_t now_ns);
  /// Replaces the stream rates (reliable); false as SendCommand.
  bool Subscribe(std::span<const wire::StreamRate> streams, int64_t now_ns);
  /// Says Goodbye (three times, 10 ms apart, from Poll) and closes.
  void Close(int64_t now_ns);

  ConnectionState state() const { return state_; }
  CloseReason close_reason() const { return close_reason_; }
  bool finished() const { return state_ == ConnectionState::kClosed && goodbyes_left_ == 0; }
  const std::optional<protocol::Welcome>& welcome() const { return welcome_; }
  const std::optional<protocol::Reject>& reject() const { return reject_; }
  wire::GoodbyeReason server_goodbye() const { return server_goodbye_; }
  const protocol::ClockSync& clock() const { return clock_; }
  const ConnectionCounters& counters() const { return counters_; }
  /// When the last datagram from the server arrived (0: none yet).
  int64_t last_received_ns() const { return last_received_ns_; }
  const std::optional<ContactSample>& contact_model() const { return contact_; }
  const std::optional<protocol::ProxyState>& proxy_state() const { return proxy_; }
  /// The newest state of every probe heard of within `max_age_ticks` of the newest.
  std::vector<protocol::ProxyState> proxy_states(uint64_t max_age_ticks = 200) const;
  const std::optional<protocol::Stats>& stats() const { return stats_; }
  /// Every surface vertex's newest position (3 floats each), empty before the Welcome.
  std::span<const float> frame_positions() const;
  uint32_t newest_frame() const;
  /// The server tick of the newest complete frame (0 before one).
  uint64_t newest_frame_tick() const { return completed_frame_tick_; }
  /// Frames the server sent us since the first chunk we received (frame ids count up by one
  /// per frame sent to the session), whether or not they completed here.
  uint64_t frames_seen() const;
  /// Complete once both parts arrived (fetch_mesh).
  const std::optional<SurfaceMesh>& mesh() const { return mesh_; }

 private:
  // These send out_.message (set it first: nothing is copied or allocated). Transmit returns
  // the encoded bytes (empty if they did not encode), sent or not.
  std::span<const uint8_t> Transmit(wire::Channel channel, uint32_t sequence, int64_t now_ns);
  bool SendReliable(int64_t now_ns);
  void SendUnreliable(int64_t now_ns);
  void SendHandshake(int64_t now_ns);
  void SetState(ConnectionState state, CloseReason reason = CloseReason::kNone);
  bool CountChannel(const protocol::Envelope& e);  // true: the newest of its channel
  void OnHandshake(const protocol::Datagram& d, int64_t now_ns);
  void OnControl(const protocol::Datagram& d, int64_t now_ns);
  void OnStream(const protocol::Datagram& d, int64_t now_ns);
  void OnMeshChunk(const protocol::MeshChunk& chunk, int64_t now_ns);
  void OnFrameChunk(const protocol::VertexFrameChunk& chunk);
  void RequestMissingChunks(int64_t now_ns);
  int64_t RetransmitTimeoutNs() const;
  // Every datagram leaves through here: sealed in the sealed mode (as a handshake until the
  // Welcome gave the session's keys), as it is otherwise.
  bool SendOut(std::span<const uint8_t> plain);
  // The sealed mode: the plain datagram inside `bytes`, or empty (counted) if it did not open.
  std::span<const uint8_t> Unseal(std::span<const uint8_t> bytes);

  ConnectionSettings settings_;
  ConnectionEvents events_;
  Send send_;
  std::optional<protocol::HandshakeSealer> handshake_sealer_;
  protocol::KeyPair key_pair_;      // this connection's, for the session's exchange
  protocol::SessionSealer sealer_;  // ready once the Welcome came
  alignas(8) std::array<uint8_t, protocol::kMaxSealedBytes> opened_{};
  std::array<uint8_t, protocol::kMaxSealedBytes> sealed_{};
  protocol::Encoder encoder_;
  protocol::Datagram in_, out_;  // scratch, so that nothing is allocated per datagram

  ConnectionState state_ = ConnectionState::kIdle;
  CloseReason close_reason_ = CloseReason::kNone;
  wire::GoodbyeReason server_goodbye_ = wire::GoodbyeReason::ClientQuit;
  protocol::Hello hello_;
  protocol::BoundedVector<uint8_t, protocol::kCookieBytes> cookie_;
  int handshake_attempts_ = 0;
  int64_t next_handshake_ns_ = 0;
  // When the first Hello of this handshake went out: a Challenge that echoes an older one is
  // stale (replayed or delayed) and is ignored.
  int64_t hellos_since_ns_ = 0;
  // Handshakes started over after a Reject of the cookie: a few, not forever.
  static constexpr int kMaxHandshakeRestarts = 3;
  int handshake_restarts_ = 0;

  // Envelope state.
  uint64_t session_id_ = 0;
  std::array<uint32_t, wire::kChannelCount>
      sequence_{};  // per channel, the last sent (not Control)
  protocol::Envelope newest_received_;
  int64_t newest_received_ns_ = 0, last_received_ns_ = 0, last_sent_ns_ = 0, last_now_ns_ = 0;
  protocol::ClockSync clock_;
  protocol::ControlSender control_{3};       // Hello was Control 1 and Connect 2
  protocol::ControlReceiver control_in_{2};  // the Welcome is the server's Control 2
  bool ack_owed_ = false;
  uint32_t next_command_id_ = 1;

  // Leaving.
  int goodbyes_left_ = 0;
  int64_t next_goodbye_ns_ = 0;

  // Latest values.
  std::optional<protocol::Welcome> welcome_;
  std::optional<protocol::Reject> reject_;
  std::optional<ContactSample> contact_;
  std::optional<protocol::ProxyState> proxy_;                     // the newest of any probe
  std::array<std::optional<protocol::ProxyState>, 256> proxies_;  // by probe id
  std::optional<protocol::Stats> stats_;
  ConnectionCounters counters_;

  // Pose -> model latency: send times of the last poses by sequence.
  static constexpr int kPoseHistory = 4096;
  std::vector<int64_t> pose_sent_ns_;
  std::vector<uint32_t> pose_sequence_of_slot_;
  uint32_t newest_answered_pose_ = 0;

  // Mesh and frames.
  // The parts this object has (MeshParts), by wire::MeshPart; null for the others.
  std::array<std::unique_ptr<protocol::MeshPartAssembler>, protocol::kMeshPartCount> parts_;
  int64_t last_mesh_chunk_ns_ = 0;
  std::optional<SurfaceMesh> mesh_;
  std::unique_ptr<protocol::VertexFrameAssembler> frames_;
  std::optional<uint32_t> completed_frame_, first_frame_;
  uint64_t completed_frame_tick_ = 0;
};

}  // namespace hapfem::client
