#include "server/session_manager.h"

#include <sodium.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <system_error>
#include <thread>

#include "protocol/chunking.h"
#include "server/wire_convert.h"

namespace hapfem::server {
namespace {

std::string Describe(const asio::ip::udp::endpoint& peer) {
  return peer.address().to_string() + ":" + std::to_string(peer.port());
}

}  // namespace

SessionManager::SessionManager(const DaemonConfig& config, Simulation* simulation,
                               DatagramSink* sink, int64_t now_ns)
    : config_(config),
      sim_(simulation),
      sink_(sink),
      gate_(config.sessions, config.hello_freshness_s, now_ns),
      session_packet_burst_(std::max(8.0, config.sessions.session_packets_per_s / 4)),
      source_limiter_(config.sessions.source_packets_per_s,
                      std::max(8.0, config.sessions.source_packets_per_s / 4)),
      keys_(config_.key, config_.clients),
      sessions_({config.sessions.max_sessions, config.sessions.max_sessions_per_address,
                 config.sessions.max_haptic_sessions}),
      scene_(&simulation->current_scene()->model()),
      frames_(&simulation->current_scene()->frames()),
      broker_(
          config_, &simulation->commands(), scene_->summary().mesh_version + 1,
          [this](uint64_t session_id, uint32_t command_id, wire::ErrorCode error,
                 const std::string& detail,
                 int64_t when_ns) { SendResult(session_id, command_id, error, detail, when_ns); },
          [this](int level, std::string text) { Log(level, std::move(text)); }, &counters_) {}

SessionManager::~SessionManager() = default;

std::vector<LogLine> SessionManager::TakeLog() {
  std::vector<LogLine> lines;
  lines.swap(log_);
  return lines;
}

void SessionManager::Log(int level, std::string text) {
  if (log_.size() < 1000) log_.push_back({level, std::move(text)});
}

// ------------------------------------------------------------------ intake

void SessionManager::OnDatagram(const asio::ip::udp::endpoint& from, std::span<const uint8_t> bytes,
                                int64_t now_ns) {
  ++counters_.received;
  counters_.bytes_in += bytes.size();
  const size_t received_size = bytes.size();  // what travelled (sealed, in the sealed mode)
  Session* const peer = sessions_.FindByPeer(from);
  if (!peer) counters_.unvalidated_bytes_in += bytes.size();
  // Budgets (docs/OPERATIONS.md "Sessions and limits"): a datagram from a session's address
  // and port is charged to that session once it authenticates (its session id, and in the
  // sealed mode its keys), so that no one else's traffic spends it; any other datagram to its
  // source address's budget for unauthenticated traffic, before any work is done on it.
  if (!peer && !source_limiter_.Allow(from.address(), now_ns))
    return Drop(DropReason::kRateLimited);

  // The sealed mode: nothing is read that does not open with the key; a stranger's datagram
  // is dropped without a reply.
  uint64_t sealed_for = 0;  // the session whose keys opened it; 0: the handshake's
  handshake_key_ = nullptr;
  if (!keys_.empty()) {
    if (const std::optional<DropReason> refused = OpenSealed(from, &bytes, &sealed_for)) {
      if (peer && !source_limiter_.Allow(from.address(), now_ns))
        return Drop(DropReason::kRateLimited);
      return Drop(*refused);
    }
  }

  const protocol::DecodeResult decoded = protocol::Decode(bytes, &in_);
  if (peer) {
    const bool authenticated = decoded.envelope_read && in_.envelope.session_id == peer->id &&
                               (keys_.empty() || sealed_for == peer->id);
    if (!(authenticated ? TakeToken(&peer->packet_budget, config_.sessions.session_packets_per_s,
                                    session_packet_burst_, now_ns)
                        : source_limiter_.Allow(from.address(), now_ns))) {
      return Drop(DropReason::kRateLimited);
    }
  }
  if (!decoded.ok()) {
    if (decoded.gate == wire::GateError::kVersion && !peer) {
      // Tell a client of another version which versions this server speaks (if that is
      // smaller than what it sent). The datagram is still counted as dropped.
      in_.envelope = {};
      Reject(from, received_size, wire::RejectReason::VersionUnsupported,
             "this server speaks protocol version 1", now_ns);
    }
    // A session's own datagram with a bad value is answered (docs/PROTOCOL.md section 4):
    // a reliable Control one is consumed and acknowledged, so that it cannot wedge the stream.
    if (decoded.envelope_read && in_.envelope.session_id != 0 &&
        (keys_.empty() || in_.envelope.session_id == sealed_for)) {
      Session* const s = sessions_.Find(in_.envelope.session_id);
      if (s && s->peer == from && !s->closing()) {
        RefuseInSession(s, wire::ErrorCode::BadValue,
                        std::string(decoded.bad_field) + ": a value is out of range", now_ns);
      }
    }
    return Drop(DropReasonOf(decoded.gate));
  }
  // A session's datagrams in its own box, the handshake's in the handshake's.
  if (!keys_.empty() && in_.envelope.session_id != sealed_for)
    return Drop(DropReason::kUnauthenticated);
  if (in_.envelope.session_id == 0) return OnHandshake(from, received_size, now_ns);

  Session* const s = sessions_.Find(in_.envelope.session_id);
  if (!s) return Drop(DropReason::kNoSession);
  if (s->peer != from) return Drop(DropReason::kWrongSource);
  if (s->closing()) return Drop(DropReason::kClosing);
  ++s->counters.received;
  s->counters.bytes_in += received_size;
  OnSessionDatagram(s, now_ns);
}

void SessionManager::OnHandshake(const asio::ip::udp::endpoint& from, size_t size, int64_t now_ns) {
  if (in_.envelope.channel != wire::Channel::Control) return Drop(DropReason::kNoSession);
  if (std::holds_alternative<protocol::Hello>(in_.message)) return OnHello(from, size, now_ns);
  if (std::holds_alternative<protocol::Connect>(in_.message)) return OnConnect(from, size, now_ns);
  Drop(DropReason::kNoSession);
}

void SessionManager::OnHello(const asio::ip::udp::endpoint& from, size_t size, int64_t now_ns) {
  if (size < wire::kMinHelloBytes) return Drop(DropReason::kHelloTooSmall);
  // The sealed mode: a Hello is answered once, and only while its clock is fresh; a replayed
  // one gets nothing (and spends no budget).
  if (!keys_.empty()) {
    if (const std::optional<DropReason> refused =
            gate_.AdmitSealedHello(std::get<protocol::Hello>(in_.message).sent_unix_ms,
                                   protocol::UnixNowMs(), handshake_nonce_, now_ns)) {
      return Drop(*refused);
    }
  }
  if (shutting_down_) {
    Applied();
    return Reject(from, size, wire::RejectReason::ShuttingDown, "the server is stopping", now_ns);
  }
  if (!gate_.TakeReplyBudget(from, now_ns)) return Drop(DropReason::kHandshakeLimited);
  auto& challenge = Compose<protocol::Challenge>();
  challenge.cookie.Assign(gate_.IssueCookie(from, now_ns));
  challenge.cookie_lifetime_ms = static_cast<uint32_t>(gate_.cookie_lifetime_ms());
  if (ReplyUnvalidated(from, size, now_ns)) ++counters_.challenges;
  Applied();
}

std::optional<DropReason> SessionManager::OpenSealed(const asio::ip::udp::endpoint& from,
                                                     std::span<const uint8_t>* bytes,
                                                     uint64_t* session_id) {
  const std::optional<protocol::SealedHeader> header = protocol::ReadSealedHeader(*bytes);
  if (!header) return DropReason::kUnauthenticated;
  if (header->kind != protocol::kSealedSession) {
    if (bytes->size() >= protocol::kSealedHeaderBytes + protocol::kHandshakeNonceBytes) {
      std::copy_n(bytes->begin() + protocol::kSealedHeaderBytes, handshake_nonce_.size(),
                  handshake_nonce_.begin());
    }
    // The key the header names (a client's own, or the shared one), and only that key.
    handshake_key_ = keys_.Find(header->id);
    if (handshake_key_) *bytes = handshake_key_->sealer.Open(*bytes, opened_);
    if (!handshake_key_ || bytes->empty()) {
      handshake_key_ = nullptr;
      return DropReason::kUnauthenticated;
    }
    return std::nullopt;
  }
  Session* const s = sessions_.Find(header->id);
  if (!s) return DropReason::kNoSession;
  if (s->peer != from) return DropReason::kWrongSource;
  switch (s->sealer.Open(*bytes, opened_, bytes)) {
    case protocol::SessionSealer::Opened::kOk:
      *session_id = s->id;
      return std::nullopt;
    case protocol::SessionSealer::Opened::kReplayed:
      return DropReason::kReplayed;
    default:
      return DropReason::kUnauthenticated;
  }
}

void SessionManager::OnConnect(const asio::ip::udp::endpoint& from, size_t size, int64_t now_ns) {
  const auto& connect = std::get<protocol::Connect>(in_.message);
  Cookie cookie;
  std::copy(connect.cookie.begin(), connect.cookie.end(), cookie.begin());
  // A cookie opens one session: a Connect replayed after its session left opens nothing and
  // gets nothing (a repeated Connect of the live session gets its Welcome again, below).
  if (gate_.CookieUsed(cookie, now_ns)) {
    const Session* const known = sessions_.FindByPeer(from);
    if (!known || known->cookie != cookie) return Drop(DropReason::kReplayed);
  }
  Applied();
  switch (gate_.CheckCookie(cookie, from, now_ns)) {
    case CookieJar::Verdict::kInvalid:
      return Reject(from, size, wire::RejectReason::CookieInvalid, "cookie not valid", now_ns);
    case CookieJar::Verdict::kExpired:
      return Reject(from, size, wire::RejectReason::CookieExpired, "cookie expired", now_ns);
    case CookieJar::Verdict::kValid:
      break;
  }
  // A repeated Connect: the Welcome was lost. A new cookie from the same address and port:
  // the client started over, and its old session goes.
  if (Session* const old = sessions_.FindByPeer(from)) {
    if (old->cookie == cookie && old->key == handshake_key_ && !old->closing())
      return SendWelcome(old, now_ns);
    Log(spdlog::level::info, "session " + std::to_string(old->id) + " replaced by a new one");
    Remove(old->id);
  }
  if (shutting_down_)
    return Reject(from, size, wire::RejectReason::ShuttingDown, "the server is stopping", now_ns);
  switch (sessions_.CanOpen(from.address())) {
    case SessionTable::Refusal::kFull:
      return Reject(from, size, wire::RejectReason::ServerFull, "no free session", now_ns);
    case SessionTable::Refusal::kAddressFull:
      return Reject(from, size, wire::RejectReason::ServerFull, "no free session for this address",
                    now_ns);
    case SessionTable::Refusal::kNone:
      break;
  }
  const protocol::Hello& hello = connect.hello;
  // A client's own key grants the roles its credential names.
  if (handshake_key_ && handshake_key_->credential &&
      !(handshake_key_->credential->roles & (uint32_t{1} << static_cast<unsigned>(hello.role)))) {
    return Reject(from, size, wire::RejectReason::RoleUnavailable,
                  std::string("this client's credential does not grant the role ") +
                      wire::EnumNameRole(hello.role),
                  now_ns);
  }
  if (hello.role == wire::Role::Haptic &&
      !(hello.device_limits.max_force_n() > 0 && hello.device_limits.max_stiffness_n_per_m() > 0)) {
    return Reject(from, size, wire::RejectReason::BadRequest,
                  "a haptic client must give its device limits (force and stiffness > 0)", now_ns);
  }
  // The sealed mode: the session's keys from the exchange (the client's public key rides in
  // its Connect, the server's goes back in the Welcome).
  std::optional<SessionSealing> sealing;
  if (handshake_key_) {
    const protocol::KeyPair pair = protocol::KeyPair::Generate();
    sealing.emplace().public_key = pair.public_key;
    sealing->key = handshake_key_;
    if (!protocol::ServerSessionKeys(pair, connect.public_key, handshake_key_->key,
                                     &sealing->keys)) {
      return Reject(from, size, wire::RejectReason::BadRequest,
                    "the sealed mode needs the client's public key in its Connect", now_ns);
    }
  }
  if (Open(from, cookie, hello, sealing, now_ns) == nullptr) {
    return Reject(from, size, wire::RejectReason::RoleUnavailable, "no free probe", now_ns);
  }
  gate_.MarkCookieUsed(cookie, now_ns);
}

Session* SessionManager::Open(const asio::ip::udp::endpoint& from, const Cookie& cookie,
                              const protocol::Hello& hello,
                              const std::optional<SessionSealing>& sealing, int64_t now_ns) {
  const StreamGrants grants = Grant(hello.role, {hello.streams.data(), hello.streams.size()});
  // Sessions that send poses hold a probe slot: haptic ones, and load tests that want forces.
  const bool needs_probe = grants.contact_models_hz > 0;
  if (needs_probe && !sessions_.probe_free()) return nullptr;
  Session& s = sessions_.Open(from, needs_probe);
  const uint64_t id = s.id;
  const int slot = s.probe_slot;
  s.cookie = cookie;
  s.role = hello.role;
  s.name = std::string(hello.client_name.view());
  // Commands: a client's own credential says which; otherwise [authority] by role.
  const ClientCredential* credential = sealing && sealing->key ? sealing->key->credential : nullptr;
  s.commands = credential ? credential->commands : broker_.GrantedTo(hello.role);
  s.guard = config_.force;
  s.guard.max_force_n =
      std::min(s.guard.max_force_n, static_cast<double>(hello.device_limits.max_force_n()));
  s.max_stiffness_n_per_m = hello.device_limits.max_stiffness_n_per_m();
  s.coupling.stiffness_n_per_m =
      std::min(config_.probe.coupling.stiffness_n_per_m, s.max_stiffness_n_per_m);
  s.coupling.damping_n_s_per_m =
      std::min(config_.probe.coupling.damping_n_s_per_m,
               static_cast<double>(hello.device_limits.max_damping_n_s_per_m()));
  if (sealing) {
    s.key = sealing->key;
    s.sealer = protocol::SessionSealer(id, sealing->keys);
    s.public_key = sealing->public_key;
  }
  s.control_in = ControlReceiver(in_.envelope.sequence + 1);
  s.newest_received = in_.envelope;
  s.newest_received_ns = now_ns;
  s.last_received_ns = s.last_sent_ns = s.newest_pose_ns = now_ns;
  s.streams.Start(grants, now_ns);
  s.body_resets_reported = tick_.body_resets;
  if (slot >= 0) {
    ProbeInput& in = sim_->probe_slot(slot).write_slot();
    in = ProbeInput();
    in.session_id = id;  // holds the slot; no pose yet
    in.guard = s.guard;
    in.coupling = s.coupling;
    in.max_stiffness_n_per_m = s.max_stiffness_n_per_m;
    sim_->probe_slot(slot).Publish();
  }
  ++counters_.sessions_opened;
  Log(spdlog::level::info, "session " + std::to_string(id) +
                               " opened: " + wire::EnumNameRole(s.role) + " \"" + s.name +
                               "\" from " + Describe(from) +
                               (credential ? " with the credential of " + credential->name : "") +
                               (slot >= 0 ? ", probe " + std::to_string(slot) : ""));
  SendWelcome(&s, now_ns);
  return &s;
}

StreamGrants SessionManager::Grant(wire::Role role,
                                   std::span<const wire::StreamRate> wanted) const {
  return GrantStreams(role, wanted, static_cast<float>(config_.tick_rate_hz),
                      static_cast<float>(config_.frames.max_rate_hz));
}

void SessionManager::SendWelcome(Session* s, int64_t now_ns) {
  // A repeated Connect gets the same datagram again.
  if (s->control.SendAgain(kWelcomeSequence, [&](std::span<const uint8_t> b) {
        SendBytes(s, b, now_ns, SealWith::kHandshakeKey);
      })) {
    return;
  }
  auto& w = Compose<protocol::Welcome>();
  w.session_id = s->id;
  w.tick_rate_hz = static_cast<float>(config_.tick_rate_hz);
  const StreamGrants& g = s->streams.grants();
  for (auto [stream, hz] : {std::pair{wire::Stream::ContactModels, g.contact_models_hz},
                            {wire::Stream::ProxyStates, g.proxy_states_hz},
                            {wire::Stream::VertexFrames, g.vertex_frames_hz},
                            {wire::Stream::Stats, g.stats_hz}}) {
    if (hz > 0) w.granted.PushBack(wire::StreamRate(stream, hz));
  }
  w.object = scene_->summary();
  w.ping_interval_ms = static_cast<uint32_t>(config_.sessions.ping_interval_ms);
  w.warn_after_ms = static_cast<uint32_t>(config_.sessions.warn_after_ms);
  w.drop_after_ms = static_cast<uint32_t>(config_.sessions.drop_after_ms);
  w.server_name.Assign(config_.sessions.server_name);
  if (s->key) w.public_key.Assign(s->public_key);
  w.tool = ToWire(config_.probe.tool);
  const Vec3& gravity = scene_->scene().config.boundary.gravity_m_per_s2;
  w.gravity_m_per_s2 = ToWire(gravity);
  w.up = UpFromGravity(gravity);
  TransmitReliable(s, now_ns);
}

void SessionManager::Reject(const asio::ip::udp::endpoint& to, size_t request_size,
                            wire::RejectReason reason, const std::string& detail, int64_t now_ns) {
  // A Reject answers an address that has not proven it receives there: inside the handshake's
  // budget, as a Challenge is (docs/PROTOCOL.md section 5).
  if (!gate_.TakeReplyBudget(to, now_ns)) {
    ++counters_.replies_withheld;
    return;
  }
  auto& r = Compose<protocol::Reject>();
  r.reason = reason;
  r.detail.Assign(detail.substr(0, protocol::kMaxDetailBytes));
  r.min_version = r.max_version = wire::kProtocolVersion;
  if (ReplyUnvalidated(to, request_size, now_ns)) ++counters_.rejects;
}

bool SessionManager::ReplyUnvalidated(const asio::ip::udp::endpoint& to, size_t request_size,
                                      int64_t now_ns) {
  protocol::Envelope& e = out_.envelope;
  e = protocol::Envelope();
  e.channel = wire::Channel::Control;
  e.sequence = 1;
  e.send_time_ns = now_ns;
  e.echo_channel = in_.envelope.channel;
  e.echo_sequence = in_.envelope.sequence;
  e.echo_send_time_ns = in_.envelope.send_time_ns;
  e.control_ack = in_.envelope.sequence;
  const std::span<const uint8_t> bytes =
      Sealed(nullptr, encoder_.Encode(out_), SealWith::kHandshakeKey);
  // Anti-amplification: fewer bytes than the request to an address not yet validated.
  if (bytes.empty() || !HandshakeGate::ReplySmallEnough(bytes.size(), request_size)) {
    ++counters_.replies_withheld;
    return false;
  }
  if (!sink_->Send(to, bytes)) {
    ++counters_.send_failures;
    return false;
  }
  ++counters_.sent;
  counters_.bytes_out += bytes.size();
  counters_.unvalidated_bytes_out += bytes.size();
  return true;
}

void SessionManager::OnSessionDatagram(Session* s, int64_t now_ns) {
  const protocol::Envelope& e = in_.envelope;
  s->last_received_ns = now_ns;
  s->warned_silent = false;
  if (!protocol::IsReliableControl(in_)) s->clock.Add(e, now_ns);
  s->newest_received = e;
  s->newest_received_ns = now_ns;
  s->control.Acknowledge(e.control_ack);
  if (e.channel == wire::Channel::Probe) {
    if (const auto* pose = std::get_if<protocol::ProbePose>(&in_.message))
      return OnProbePose(s, *pose, now_ns);
    SendError(s, wire::ErrorCode::NotAllowed, "only ProbePose goes on the Probe channel", e.channel,
              e.sequence, now_ns);
    return Drop(DropReason::kNotAllowed);
  }
  if (e.channel == wire::Channel::Control) return OnControl(s, now_ns);
  SendError(s, wire::ErrorCode::NotAllowed, "clients send on the Probe and Control channels only",
            e.channel, e.sequence, now_ns);
  Drop(DropReason::kNotAllowed);
}

void SessionManager::RefuseInSession(Session* s, wire::ErrorCode code, const std::string& detail,
                                     int64_t now_ns) {
  const protocol::Envelope& e = in_.envelope;
  ++s->counters.received;
  s->last_received_ns = now_ns;
  if (e.channel == wire::Channel::Control) {
    switch (s->control_in.Classify(e.sequence)) {
      case ControlReceiver::Order::kNext:
        s->control_in.Advance();  // a reliable message, refused: it takes its sequence
        s->ack_owed_since_ns = now_ns;
        break;
      case ControlReceiver::Order::kDuplicate:
        s->ack_owed_since_ns = now_ns;  // a repeat (or an unreliable one): acknowledge again
        return;
      case ControlReceiver::Order::kAhead:
        return;  // its sender repeats it once the one before arrived
    }
  }
  SendError(s, code, detail, e.channel, e.sequence, now_ns);
}

void SessionManager::OnControl(Session* s, int64_t now_ns) {
  const protocol::Envelope& e = in_.envelope;
  // Unreliable control: processed on arrival, no sequence of its own.
  if (std::holds_alternative<protocol::Ping>(in_.message)) {
    Compose<protocol::Pong>().ping_sequence = e.sequence;
    Transmit(s, wire::Channel::Control, now_ns);
    return Applied();
  }
  if (std::holds_alternative<protocol::Pong>(in_.message)) return Applied();
  if (const auto* bye = std::get_if<protocol::Goodbye>(&in_.message)) {
    Log(spdlog::level::info, "session " + std::to_string(s->id) + " said goodbye (" +
                                 wire::EnumNameGoodbyeReason(bye->reason) + ")");
    Remove(s->id);
    return Applied();
  }

  switch (s->control_in.Classify(e.sequence)) {
    case ControlReceiver::Order::kDuplicate:
      s->ack_owed_since_ns = now_ns;  // our acknowledgement was lost: send it again
      return Drop(DropReason::kDuplicate);
    case ControlReceiver::Order::kAhead:
      return Drop(DropReason::kOutOfOrder);
    case ControlReceiver::Order::kNext:
      break;
  }
  s->control_in.Advance();
  s->ack_owed_since_ns = now_ns;
  if (const auto* m = std::get_if<protocol::Subscribe>(&in_.message)) {
    StreamGrants grants = Grant(s->role, {m->streams.data(), m->streams.size()});
    if (s->probe_slot < 0) grants.contact_models_hz = 0;  // a probe is held from the hello
    s->streams.Regrant(grants);
  } else if (const auto* r = std::get_if<protocol::MeshRequest>(&in_.message)) {
    if (r->object_id != scene_->summary().object_id) {
      SendError(s, wire::ErrorCode::BadValue, "no object " + std::to_string(r->object_id),
                e.channel, e.sequence, now_ns);
    } else {
      OnMeshRequest(s, r->part);
    }
  } else if (const auto* missing = std::get_if<protocol::MissingChunks>(&in_.message)) {
    OnMissingChunks(s, *missing);
  } else if (const auto* command = std::get_if<protocol::Command>(&in_.message)) {
    OnCommand(s, *command, now_ns);
  } else if (const auto* error = std::get_if<protocol::Error>(&in_.message)) {
    Log(spdlog::level::warn, "session " + std::to_string(s->id) +
                                 " reports an error: " + wire::EnumNameErrorCode(error->code) +
                                 " " + std::string(error->detail.view()));
  } else {
    // A server's message, or a repeated handshake: consumed (acknowledged) and answered.
    SendError(s, wire::ErrorCode::UnknownMessage, "not a message a server receives in a session",
              e.channel, e.sequence, now_ns);
    return Drop(DropReason::kUnexpected);
  }
  Applied();
}

void SessionManager::OnProbePose(Session* s, const protocol::ProbePose& pose, int64_t now_ns) {
  if (s->probe_slot < 0) {
    SendError(s, wire::ErrorCode::NotAllowed, "this session holds no probe", in_.envelope.channel,
              in_.envelope.sequence, now_ns);
    return Drop(DropReason::kNotAllowed);
  }
  const uint32_t sequence = in_.envelope.sequence;
  if (s->newest_pose_sequence != 0) {
    if (!SequenceNewer(sequence, s->newest_pose_sequence)) {
      ++s->counters.poses_reordered;
      return Drop(DropReason::kStale);
    }
    s->counters.poses_lost += sequence - s->newest_pose_sequence - 1;
  }
  s->newest_pose_sequence = sequence;
  s->newest_pose_ns = now_ns;
  ++s->counters.poses;

  ProbeInput& in = sim_->probe_slot(s->probe_slot).write_slot();
  in.session_id = s->id;
  in.pose_sequence = sequence;
  in.received_ns = now_ns;
  in.position_m = FromWire(pose.pose.position_m());
  in.orientation = FromWire(pose.pose.orientation());
  in.velocity_m_per_s = FromWire(pose.linear_velocity_m_per_s);
  in.grasp = pose.grasp;
  in.guard = s->guard;
  in.coupling = s->coupling;
  in.max_stiffness_n_per_m = s->max_stiffness_n_per_m;
  sim_->probe_slot(s->probe_slot).Publish();
  Applied();
}

void SessionManager::OnMeshRequest(Session* s, wire::MeshPart part) {
  // A part the scene does not have (a visual part without a visual surface) has no chunk.
  const int count = protocol::ElementCount(part, scene_->frames().Part(part));
  s->mesh.Request(scene_->summary().mesh_version, part,
                  protocol::ChunkCount(count, protocol::ShapeOf(part).per_chunk));
}

void SessionManager::OnMissingChunks(Session* s, const protocol::MissingChunks& m) {
  // About another mesh: the client will see the newer version in the frames.
  if (m.object_id != scene_->summary().object_id ||
      m.mesh_version != scene_->summary().mesh_version) {
    return;
  }
  s->mesh.Missing(m.mesh_version, m.part, {m.chunk_indices.data(), m.chunk_indices.size()});
}

void SessionManager::OnCommand(Session* s, const protocol::Command& m, int64_t now_ns) {
  broker_.OnCommand(s->id, s->commands, &s->command_rate, m, *scene_, now_ns);
}

}  // namespace hapfem::server
