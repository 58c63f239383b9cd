#pragma once
// The network thread's logic, without the sockets (docs/PROTOCOL.md, docs/OPERATIONS.md): it
// opens and authenticates each datagram, charges it to a budget, decodes it and dispatches it
// — the handshake through the HandshakeGate, sessions kept in the SessionTable, commands to the
// CommandBroker — and after every tick sends the streams each session's StreamSchedule and
// MeshTransfer say are due (contact models, proxy states, vertex frames, stats, mesh chunks),
// composing, sealing and counting what it sends. Datagrams come in through OnDatagram and go
// out through a DatagramSink, so the logic is tested without a network; the daemon's Network
// class feeds it from an Asio socket.
//
// Threads: every method runs on the network thread. It talks to the simulation thread only
// through the Simulation's lock-free buffers.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <asio/ip/udp.hpp>

#include "protocol/codec.h"
#include "server/command_broker.h"
#include "server/cookie_jar.h"
#include "server/daemon_config.h"
#include "server/handshake_gate.h"
#include "server/latency_histogram.h"
#include "server/net_counters.h"
#include "server/rate_limiter.h"
#include "server/rotation_spread_watch.h"
#include "server/session.h"
#include "server/session_table.h"
#include "server/simulation.h"

namespace hapfem::server {

class DatagramSink {
 public:
  virtual ~DatagramSink() = default;
  /// Sends one datagram; false if the socket refused it.
  virtual bool Send(const asio::ip::udp::endpoint& to, std::span<const uint8_t> bytes) = 0;
};

/// Something to write in the log, collected on the network thread and logged by its owner.
struct LogLine {
  int level;  // spdlog::level::level_enum values
  std::string text;
};

class SessionManager {
 public:
  /// @param simulation must outlive this; its first scene is current.
  SessionManager(const DaemonConfig& config, Simulation* simulation, DatagramSink* sink,
                 int64_t now_ns);
  ~SessionManager();

  /// One received datagram.
  void OnDatagram(const asio::ip::udp::endpoint& from, std::span<const uint8_t> bytes,
                  int64_t now_ns);
  /// After the simulation published a tick (and on a timer): sends the streams that are due,
  /// retransmits, keeps sessions alive or drops them, finishes scene loads and commands.
  void Service(int64_t now_ns);
  /// The commands, scene loads and recording (CommandBroker: StartRecording and
  /// AwaitRecordingStart for recording.record_at_start, before the network thread runs).
  CommandBroker& commands() { return broker_; }
  /// SIGTERM: ramps every force to zero, then says goodbye to every client.
  void BeginShutdown(int64_t now_ns);
  /// When BeginShutdown was called; 0 before.
  int64_t shutdown_started_ns() const { return shutdown_started_ns_; }
  /// The shutdown is done: forces at zero (or the ramp timed out) and every goodbye sent.
  bool shutdown_complete() const;

  const NetCounters& counters() const { return counters_; }
  /// From a pose's datagram taken to the first contact model computed at it sent: the server's
  /// part of the device's pose -> force latency. Written and read on the network thread.
  const LatencyHistogram& pose_to_force() const { return pose_to_force_; }
  const SessionTable& sessions() const { return sessions_; }
  int64_t newest_tick() const { return tick_.tick; }
  const SceneModel* current_scene() const { return scene_; }
  /// Log lines since the last call (the owner logs them off the simulation thread).
  std::vector<LogLine> TakeLog();

 private:
  // Intake (session_manager.cc).
  void Drop(DropReason reason) { ++counters_.dropped[static_cast<size_t>(reason)]; }
  void Applied() { ++counters_.applied; }
  void OnHandshake(const asio::ip::udp::endpoint& from, size_t size, int64_t now_ns);
  void OnHello(const asio::ip::udp::endpoint& from, size_t size, int64_t now_ns);
  void OnConnect(const asio::ip::udp::endpoint& from, size_t size, int64_t now_ns);
  void OnSessionDatagram(Session* s, int64_t now_ns);
  void OnControl(Session* s, int64_t now_ns);
  // A datagram of the session that is refused (in_ holds its envelope): a reliable Control
  // one takes its sequence and is acknowledged; each is answered by an Error, budgeted.
  void RefuseInSession(Session* s, wire::ErrorCode code, const std::string& detail, int64_t now_ns);
  void OnProbePose(Session* s, const protocol::ProbePose& pose, int64_t now_ns);
  void OnSubscribe(Session* s, const protocol::Subscribe& m, int64_t now_ns);
  void OnMeshRequest(Session* s, wire::MeshPart part);
  void OnMissingChunks(Session* s, const protocol::MissingChunks& m);
  void OnCommand(Session* s, const protocol::Command& m, int64_t now_ns);
  // Answers the datagram in in_ with the message composed in out_, if it is smaller.
  bool ReplyUnvalidated(const asio::ip::udp::endpoint& to, size_t request_size, int64_t now_ns);
  void Reject(const asio::ip::udp::endpoint& to, size_t request_size, wire::RejectReason reason,
              const std::string& detail, int64_t now_ns);
  StreamGrants Grant(wire::Role role, std::span<const wire::StreamRate> wanted) const;
  struct SessionSealing {
    const KeyRing::Entry* key = nullptr;  // the key the handshake opened with
    protocol::SessionKeys keys;
    protocol::PublicKey public_key{};  // the server's, for the Welcome
  };
  Session* Open(const asio::ip::udp::endpoint& from, const Cookie& cookie,
                const protocol::Hello& hello, const std::optional<SessionSealing>& sealing,
                int64_t now_ns);
  void SendWelcome(Session* s, int64_t now_ns);

  // Output (session_streams.cc). Compose the message in the scratch datagram, then Transmit it.
  template <typename M>
  M& Compose() {
    return out_.message.emplace<M>();
  }
  void FillEnvelope(Session* s, wire::Channel channel, uint32_t sequence, int64_t now_ns);
  void Transmit(Session* s, wire::Channel channel, int64_t now_ns);
  bool TransmitReliable(Session* s, int64_t now_ns);
  // Which key seals a datagram in the sealed mode.
  enum class SealWith { kSessionKeys, kHandshakeKey };
  static SealWith SealingOfControl(uint32_t sequence) {
    return sequence == kWelcomeSequence ? SealWith::kHandshakeKey : SealWith::kSessionKeys;
  }
  void SendBytes(Session* s, std::span<const uint8_t> bytes, int64_t now_ns,
                 SealWith seal = SealWith::kSessionKeys);
  void SendError(Session* s, wire::ErrorCode code, const std::string& detail, wire::Channel channel,
                 uint32_t sequence, int64_t now_ns);
  void SendResult(uint64_t session_id, uint32_t command_id, wire::ErrorCode error,
                  const std::string& detail, int64_t now_ns);
  void SendTickStreams(int64_t now_ns);
  void SendContactModel(Session* s, const ProbeOutput& p, int64_t now_ns);
  void SendProxyStates(Session* s, int64_t now_ns);
  void SendFrame(Session* s, const SurfaceFrame& frame, int64_t now_ns);
  void SendStats(Session* s, int64_t now_ns);
  void SendMeshChunks(Session* s, int64_t now_ns);
  // Whether the session's bulk byte budget (frames and mesh chunks;
  // sessions.session_bytes_per_s) has room for another datagram.
  bool BulkBudgetLeft(Session* s, int64_t now_ns);
  void Housekeep(int64_t now_ns);
  void StartClosing(Session* s, wire::GoodbyeReason reason, int64_t now_ns);
  void Remove(uint64_t session_id);
  // Tells the simulation that `slot` is free (-1: nothing to tell).
  void PublishFreeSlot(int slot);
  void Log(int level, std::string text);

  DaemonConfig config_;
  Simulation* sim_;
  DatagramSink* sink_;
  HandshakeGate gate_;
  double session_packet_burst_;       // a quarter second of sessions.session_packets_per_s
  SourceRateLimiter source_limiter_;  // datagrams not (yet) of a session, per source address
  protocol::Encoder encoder_;
  protocol::Datagram in_;   // the datagram being handled
  protocol::Datagram out_;  // scratch for the one being sent

  // The sealed mode (security.key_file, [[security.client]]): the keys a handshake may open
  // with, the one that opened the handshake datagram being handled (its replies are sealed
  // with it), and room to open and seal in. The opened datagram is decoded in place: aligned
  // as a receive buffer is.
  KeyRing keys_;
  const KeyRing::Entry* handshake_key_ = nullptr;
  // The nonce of the sealed handshake datagram being handled (OpenSealed).
  std::array<uint8_t, protocol::kHandshakeNonceBytes> handshake_nonce_{};
  alignas(8) std::array<uint8_t, protocol::kMaxSealedBytes> opened_{};
  std::array<uint8_t, protocol::kMaxSealedBytes> sealed_{};
  // Opens a sealed datagram in place (*bytes: then the plain one, in opened_) with the
  // handshake's key or its session's (*session_id; left 0 for a handshake). @returns why it is
  // dropped, or nothing if it opened.
  std::optional<DropReason> OpenSealed(const asio::ip::udp::endpoint& from,
                                       std::span<const uint8_t>* bytes, uint64_t* session_id);
  // Seals a plain datagram for the wire: as a handshake, or in `s`'s session. Empty if it
  // cannot be sealed (then it is not sent).
  std::span<const uint8_t> Sealed(Session* s, std::span<const uint8_t> plain, SealWith seal);
  SessionTable sessions_;
  NetCounters counters_;
  LatencyHistogram pose_to_force_;

  TickOutput tick_;  // the newest tick output taken
  // The scene of the newest tick: its model, and its frames (this thread is their reader).
  const SceneModel* scene_;
  TripleBuffer<SurfaceFrame>* frames_;
  RotationSpreadWatch spread_watch_;  // of the current scene
  // Replaced scenes, freed once no output names them.
  std::vector<std::unique_ptr<SceneRuntime>> retired_;
  // Commands, scene loads and the recording (after counters_ and scene_: it uses them).
  CommandBroker broker_;

  bool shutting_down_ = false;
  int64_t shutdown_started_ns_ = 0;  // (shutting_down_ from then on)
  bool goodbyes_started_ = false;
  std::vector<LogLine> log_;
};

}  // namespace hapfem::server
