#include "clients/connection.h"

#include <algorithm>
#include <chrono>

namespace hapfem::client {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kMaxPollGapNs = 5 * kMs;
constexpr int64_t kMeshRequestAgainNs = 1000 * kMs;  // no chunk at all of a requested part
constexpr uint32_t kMaxMeshElements = 10'000'000;

// The parts of the object's mesh and how many elements each has, RestPositions first.
std::vector<std::pair<wire::MeshPart, uint32_t>> MeshParts(const protocol::ObjectSummary& o) {
  std::vector<std::pair<wire::MeshPart, uint32_t>> parts = {
      {wire::MeshPart::RestPositions, o.vertex_count},
      {wire::MeshPart::Triangles, o.triangle_count}};
  if (o.frame_layout == wire::FrameLayout::BoundNodes) {
    parts.emplace_back(wire::MeshPart::VisualTriangles, o.visual_triangle_count);
    parts.emplace_back(wire::MeshPart::VisualBinding, o.visual_vertex_count);
  }
  if (o.visual_vertex_count > 0)
    parts.emplace_back(wire::MeshPart::VisualNormals, o.visual_vertex_count);
  if (o.visual_tex_coords)
    parts.emplace_back(wire::MeshPart::VisualTexCoords, o.visual_vertex_count);
  for (auto& [part, elements] : parts) elements = std::min(elements, kMaxMeshElements);
  return parts;
}

}  // namespace

const char* ToString(ConnectionState state) {
  switch (state) {
    case ConnectionState::kIdle:
      return "idle";
    case ConnectionState::kHelloSent:
      return "hello sent";
    case ConnectionState::kConnectSent:
      return "connect sent";
    case ConnectionState::kConnected:
      return "connected";
    case ConnectionState::kClosed:
      return "closed";
  }
  return "?";
}

const char* ToString(CloseReason reason) {
  switch (reason) {
    case CloseReason::kNone:
      return "none";
    case CloseReason::kRejected:
      return "rejected";
    case CloseReason::kNoAnswer:
      return "no answer";
    case CloseReason::kTimeout:
      return "timeout";
    case CloseReason::kControlLost:
      return "control lost";
    case CloseReason::kServerGoodbye:
      return "server goodbye";
    case CloseReason::kClientGoodbye:
      return "client goodbye";
  }
  return "?";
}

Connection::Connection(ConnectionSettings settings, ConnectionEvents events, Send send)
    : settings_(std::move(settings)),
      events_(std::move(events)),
      send_(std::move(send)),
      pose_sent_ns_(kPoseHistory, 0),
      pose_sequence_of_slot_(kPoseHistory, 0) {
  if (settings_.key) {
    handshake_sealer_.emplace(*settings_.key);
    key_pair_ = protocol::KeyPair::Generate();
  }
  hello_.role = settings_.role;
  hello_.client_name.Assign(
      std::string_view(settings_.client_name).substr(0, protocol::kMaxNameBytes));
  hello_.device_limits = settings_.device_limits;
  hello_.streams.Assign(std::span(settings_.streams)
                            .first(std::min(settings_.streams.size(), protocol::kMaxStreams)));
  // Pad to the minimum Hello size (anti-amplification): measure, then add the difference.
  out_.message = hello_;
  const size_t unpadded = encoder_.Encode(out_).size();
  hello_.padding_bytes = unpadded < wire::kMinHelloBytes ? wire::kMinHelloBytes - unpadded : 0;
  for (;;) {
    out_.message = hello_;
    if (encoder_.Encode(out_).size() >= wire::kMinHelloBytes) break;
    ++hello_.padding_bytes;
  }
}

Connection::~Connection() = default;

std::span<const uint8_t> Connection::Transmit(wire::Channel channel, uint32_t sequence,
                                              int64_t now_ns) {
  protocol::Envelope& e = out_.envelope;
  e.session_id = session_id_;
  e.channel = channel;
  e.sequence = sequence;
  e.send_time_ns = now_ns;
  e.echo_channel = newest_received_.channel;
  e.echo_sequence = newest_received_.sequence;
  e.echo_send_time_ns = newest_received_.send_time_ns;
  e.echo_hold_ns = newest_received_ns_ > 0 ? now_ns - newest_received_ns_ : 0;
  e.control_ack = state_ == ConnectionState::kConnected ? control_in_.ack() : 0;
  const std::span<const uint8_t> bytes = encoder_.Encode(out_);
  if (bytes.empty() || !SendOut(bytes)) return bytes;
  ++counters_.datagrams_sent;
  counters_.bytes_sent += bytes.size();
  last_sent_ns_ = now_ns;
  if (state_ == ConnectionState::kConnected) ack_owed_ = false;
  return bytes;
}

bool Connection::SendReliable(int64_t now_ns) {
  if (state_ != ConnectionState::kConnected || control_.window_full()) return false;
  // Kept even if the socket refused it: the retransmission tries again.
  const std::span<const uint8_t> bytes =
      Transmit(wire::Channel::Control, control_.next_sequence(), now_ns);
  return !bytes.empty() && control_.Keep(bytes, now_ns, RetransmitTimeoutNs());
}

void Connection::SendUnreliable(int64_t now_ns) {
  Transmit(wire::Channel::Control, control_.newest_sequence(), now_ns);
}

int64_t Connection::RetransmitTimeoutNs() const {
  return std::max<int64_t>(protocol::ControlSender::kMinTimeoutNs,
                           clock_.valid() ? 2 * clock_.smoothed_rtt_ns() : 0);
}

bool Connection::SendOut(std::span<const uint8_t> plain) {
  if (!handshake_sealer_) return send_(plain);
  const std::span<const uint8_t> sealed =
      sealer_.ready() ? sealer_.Seal(plain, sealed_) : handshake_sealer_->Seal(plain, sealed_);
  return !sealed.empty() && send_(sealed);
}

std::span<const uint8_t> Connection::Unseal(std::span<const uint8_t> bytes) {
  const std::optional<protocol::SealedHeader> header = protocol::ReadSealedHeader(bytes);
  std::span<const uint8_t> plain;
  if (header && header->kind == protocol::kSealedHandshake) {
    plain = handshake_sealer_->Open(bytes, opened_);
  } else if (sealer_.Open(bytes, opened_, &plain) != protocol::SessionSealer::Opened::kOk) {
    plain = {};  // not sealed, not this session's, not ready yet, forged or replayed
  }
  if (plain.empty()) ++counters_.unauthenticated;
  return plain;
}

void Connection::SetState(ConnectionState state, CloseReason reason) {
  if (state == state_) return;
  state_ = state;
  if (state == ConnectionState::kClosed) close_reason_ = reason;
  if (events_.on_state) events_.on_state(state);
}

void Connection::Start(int64_t now_ns) {
  if (state_ != ConnectionState::kIdle) return;
  last_now_ns_ = now_ns;
  SetState(ConnectionState::kHelloSent);
  handshake_attempts_ = 0;
  handshake_restarts_ = 0;
  hellos_since_ns_ = now_ns;
  SendHandshake(now_ns);
}

void Connection::SendHandshake(int64_t now_ns) {
  // Hello is Control 1 and Connect Control 2, the same sequence on every attempt.
  if (state_ == ConnectionState::kHelloSent) {
    // The wall clock, for the sealed mode's freshness check (docs/PROTOCOL.md section 11).
    hello_.sent_unix_ms = protocol::UnixNowMs();
    out_.message = hello_;
    Transmit(wire::Channel::Control, 1, now_ns);
  } else {
    protocol::Connect& c = out_.message.emplace<protocol::Connect>();
    c.cookie = cookie_;
    c.hello = hello_;
    c.hello.padding_bytes = 0;
    if (handshake_sealer_) c.public_key.Assign(key_pair_.public_key);
    Transmit(wire::Channel::Control, 2, now_ns);
  }
  ++handshake_attempts_;
  next_handshake_ns_ = now_ns + settings_.hello_interval_ms * kMs;
}

bool Connection::CountChannel(const protocol::Envelope& e) {
  ChannelCounts& c = counters_.channels[static_cast<size_t>(e.channel)];
  ++c.received;
  if (c.newest == 0 || protocol::SequenceNewer(e.sequence, c.newest)) {
    if (c.newest != 0) c.lost += e.sequence - c.newest - 1;
    c.newest = e.sequence;
    return true;
  }
  ++c.reordered;
  if (c.lost > 0) --c.lost;  // counted lost when the newer one came
  return false;
}

void Connection::Receive(std::span<const uint8_t> bytes, int64_t now_ns) {
  last_now_ns_ = now_ns;
  ++counters_.datagrams_received;
  counters_.bytes_received += bytes.size();
  if (handshake_sealer_) {
    bytes = Unseal(bytes);
    if (bytes.empty()) return;
  }
  if (!protocol::Decode(bytes, &in_).ok()) {
    ++counters_.undecodable;
    return;
  }
  const protocol::Envelope& e = in_.envelope;
  if (state_ == ConnectionState::kConnected && e.session_id != session_id_) {
    ++counters_.undecodable;  // another session's, or a stale handshake
    return;
  }
  if (state_ == ConnectionState::kIdle || state_ == ConnectionState::kClosed) return;
  newest_received_ = e;
  newest_received_ns_ = last_received_ns_ = now_ns;
  if (!protocol::IsReliableControl(in_)) clock_.Add(e, now_ns);
  if (state_ != ConnectionState::kConnected) return OnHandshake(in_, now_ns);
  control_.Acknowledge(e.control_ack);
  if (e.channel == wire::Channel::Control) return OnControl(in_, now_ns);
  OnStream(in_, now_ns);
}

void Connection::OnHandshake(const protocol::Datagram& d, int64_t now_ns) {
  if (const auto* challenge = std::get_if<protocol::Challenge>(&d.message)) {
    if (state_ != ConnectionState::kHelloSent) return;
    if (d.envelope.echo_send_time_ns < hellos_since_ns_) return;  // a stale Challenge
    cookie_ = challenge->cookie;
    SetState(ConnectionState::kConnectSent);
    handshake_attempts_ = 0;
    SendHandshake(now_ns);
  } else if (const auto* reject = std::get_if<protocol::Reject>(&d.message)) {
    // A cookie the server no longer takes (a stale Challenge, a server restarted): start over
    // with a Hello, within the same attempts, rather than give up.
    if (state_ == ConnectionState::kConnectSent && handshake_restarts_ < kMaxHandshakeRestarts &&
        (reject->reason == wire::RejectReason::CookieExpired ||
         reject->reason == wire::RejectReason::CookieInvalid)) {
      ++handshake_restarts_;
      SetState(ConnectionState::kHelloSent);
      hellos_since_ns_ = now_ns;
      return SendHandshake(now_ns);
    }
    reject_ = *reject;
    SetState(ConnectionState::kClosed, CloseReason::kRejected);
  } else if (const auto* welcome = std::get_if<protocol::Welcome>(&d.message)) {
    if (control_in_.Classify(d.envelope.sequence) != protocol::ControlReceiver::Order::kNext)
      return;
    if (handshake_sealer_) {
      // The session's keys, from the server's public key in the Welcome.
      protocol::SessionKeys keys;
      if (!protocol::ClientSessionKeys(key_pair_, welcome->public_key, *settings_.key, &keys))
        return;
      sealer_ = protocol::SessionSealer(welcome->session_id, keys);
    }
    control_in_.Advance();
    welcome_ = *welcome;
    session_id_ = welcome->session_id;
    const protocol::ObjectSummary& o = welcome->object;
    if (o.vertex_count > 0 && o.vertex_count <= kMaxMeshElements)
      frames_ = std::make_unique<protocol::VertexFrameAssembler>(o.vertex_count);
    SetState(ConnectionState::kConnected);
    ack_owed_ = true;
    if (settings_.fetch_mesh) {
      for (auto& part : parts_) part.reset();
      for (const auto& [part, elements] : MeshParts(o)) {
        parts_[static_cast<int>(part)] = std::make_unique<protocol::MeshPartAssembler>(elements);
        out_.message = protocol::MeshRequest{o.object_id, part};
        SendReliable(now_ns);
      }
      last_mesh_chunk_ns_ = now_ns;
    }
  }
}

void Connection::OnControl(const protocol::Datagram& d, int64_t now_ns) {
  const protocol::Envelope& e = d.envelope;
  if (std::holds_alternative<protocol::Ping>(d.message)) {
    out_.message = protocol::Pong{e.sequence};
    return SendUnreliable(now_ns);
  }
  if (const auto* bye = std::get_if<protocol::Goodbye>(&d.message)) {
    server_goodbye_ = bye->reason;
    return SetState(ConnectionState::kClosed, CloseReason::kServerGoodbye);
  }
  if (!protocol::IsReliableControl(d.message)) return;
  switch (control_in_.Classify(e.sequence)) {
    case protocol::ControlReceiver::Order::kDuplicate:
      ack_owed_ = true;  // our acknowledgement was lost
      return;
    case protocol::ControlReceiver::Order::kAhead:
      return;  // the server repeats it after the ones before
    case protocol::ControlReceiver::Order::kNext:
      break;
  }
  control_in_.Advance();
  ack_owed_ = true;
  if (const auto* result = std::get_if<protocol::CommandResult>(&d.message)) {
    if (events_.on_command_result) events_.on_command_result(*result);
  } else if (std::holds_alternative<protocol::Error>(d.message)) {
    ++counters_.errors_received;
  }
}

void Connection::OnStream(const protocol::Datagram& d, int64_t now_ns) {
  const bool newest = CountChannel(d.envelope);
  if (const auto* model = std::get_if<protocol::ContactModel>(&d.message)) {
    if (!newest) return;
    ContactSample& sample = contact_.emplace();
    sample.model = *model;
    sample.received_ns = now_ns;
    sample.sequence = d.envelope.sequence;
    const int64_t sent_local = clock_.valid() ? clock_.ToLocal(d.envelope.send_time_ns) : now_ns;
    sample.expires_ns = std::min(sent_local, now_ns) + model->valid_for_ns;
    const uint32_t pose = model->pose_sequence;
    const size_t slot = pose % kPoseHistory;
    if (pose != 0 && protocol::SequenceNewer(pose, newest_answered_pose_) &&
        pose_sequence_of_slot_[slot] == pose) {
      newest_answered_pose_ = pose;
      if (events_.on_pose_answered) events_.on_pose_answered(pose, now_ns - pose_sent_ns_[slot]);
    }
    if (events_.on_contact_model) events_.on_contact_model(sample);
  } else if (const auto* proxy = std::get_if<protocol::ProxyState>(&d.message)) {
    if (!newest) return;
    proxy_ = *proxy;
    proxies_[proxy->probe_id] = *proxy;
    if (events_.on_proxy_state) events_.on_proxy_state(*proxy);
  } else if (const auto* stats = std::get_if<protocol::Stats>(&d.message)) {
    if (!newest) return;
    stats_ = *stats;
    if (events_.on_stats) events_.on_stats(*stats);
  } else if (const auto* chunk = std::get_if<protocol::MeshChunk>(&d.message)) {
    OnMeshChunk(*chunk, now_ns);
  } else if (const auto* frame = std::get_if<protocol::VertexFrameChunk>(&d.message)) {
    OnFrameChunk(*frame);
  }
}

void Connection::OnMeshChunk(const protocol::MeshChunk& chunk, int64_t now_ns) {
  if (!welcome_ || chunk.object_id != welcome_->object.object_id) return;
  const std::unique_ptr<protocol::MeshPartAssembler>& target = parts_[static_cast<int>(chunk.part)];
  if (!target) return;  // a part not asked for
  target->Apply(chunk);
  last_mesh_chunk_ns_ = now_ns;
  const uint32_t version = parts_[0]->mesh_version();
  for (const auto& part : parts_)
    if (part && (!part->complete() || part->mesh_version() != version)) return;
  if (mesh_ && mesh_->mesh_version == version) return;
  SurfaceMesh& m = mesh_.emplace();
  const auto copy = [](auto from, auto* to) { to->assign(from.begin(), from.end()); };
  const auto part = [&](wire::MeshPart p) -> const protocol::MeshPartAssembler* {
    return parts_[static_cast<int>(p)].get();
  };
  m.mesh_version = version;
  m.frame_layout = welcome_->object.frame_layout;
  copy(part(wire::MeshPart::RestPositions)->positions(), &m.rest_positions_m);
  copy(part(wire::MeshPart::Triangles)->indices(), &m.triangles);
  if (const auto* p = part(wire::MeshPart::VisualTriangles))
    copy(p->indices(), &m.visual_triangles);
  if (const auto* p = part(wire::MeshPart::VisualBinding)) {
    copy(p->indices(), &m.binding_indices);
    copy(p->values(), &m.binding_weights);
  }
  if (const auto* p = part(wire::MeshPart::VisualNormals)) copy(p->values(), &m.visual_normals);
  if (const auto* p = part(wire::MeshPart::VisualTexCoords))
    copy(p->values(), &m.visual_tex_coords);
  if (events_.on_mesh) events_.on_mesh(m);
}

void Connection::RequestMissingChunks(int64_t now_ns) {
  if (!parts_[0] || mesh_) return;
  // Missing chunks are asked for after the time a reliable datagram waits for its ack.
  if (now_ns - last_mesh_chunk_ns_ < RetransmitTimeoutNs()) return;
  bool asked = false;
  for (int index = 0; index < protocol::kMeshPartCount; ++index) {
    if (!parts_[index]) continue;
    const wire::MeshPart p = static_cast<wire::MeshPart>(index);
    const protocol::MeshPartAssembler& part = *parts_[index];
    if (part.complete()) continue;
    if (!part.started()) {
      // Nothing of this part yet: ask for it again after a while (the request is reliable,
      // the chunks are not).
      if (now_ns - last_mesh_chunk_ns_ < kMeshRequestAgainNs) continue;
      out_.message = protocol::MeshRequest{welcome_->object.object_id, p};
    } else {
      protocol::MissingChunks& m = out_.message.emplace<protocol::MissingChunks>();
      m.object_id = welcome_->object.object_id;
      m.mesh_version = part.mesh_version();
      m.part = p;
      part.Missing(&m.chunk_indices);
    }
    if (SendReliable(now_ns)) {
      ++counters_.missing_chunk_requests;
      asked = true;
    }
  }
  if (asked) last_mesh_chunk_ns_ = now_ns;
}

void Connection::OnFrameChunk(const protocol::VertexFrameChunk& chunk) {
  if (!frames_ || chunk.mesh_version != welcome_->object.mesh_version) {
    ++counters_.frame_chunks_stale;
    return;
  }
  if (!first_frame_) first_frame_ = chunk.frame_id;
  switch (frames_->Apply(chunk)) {
    case protocol::ChunkResult::kApplied:
      ++counters_.frame_chunks_applied;
      break;
    case protocol::ChunkResult::kDuplicate:
      ++counters_.frame_chunks_duplicate;
      break;
    case protocol::ChunkResult::kStale:
    case protocol::ChunkResult::kMismatch:
      ++counters_.frame_chunks_stale;
      break;
  }
  counters_.frames_replaced_incomplete = frames_->incomplete_frames_replaced();
  if (!frames_->newest_complete() || completed_frame_ == frames_->newest_frame()) return;
  completed_frame_ = frames_->newest_frame();
  completed_frame_tick_ = chunk.sim_tick;
  ++counters_.frames_completed;
  if (events_.on_frame) events_.on_frame(*completed_frame_, chunk.sim_tick, frames_->positions());
}

void Connection::Poll(int64_t now_ns) {
  last_now_ns_ = now_ns;
  if (goodbyes_left_ > 0 && now_ns >= next_goodbye_ns_) {
    out_.message = protocol::Goodbye{wire::GoodbyeReason::ClientQuit};
    SendUnreliable(now_ns);
    --goodbyes_left_;
    next_goodbye_ns_ = now_ns + wire::kGoodbyeSpacingNs;
  }
  if (state_ == ConnectionState::kHelloSent || state_ == ConnectionState::kConnectSent) {
    if (now_ns < next_handshake_ns_) return;
    if (handshake_attempts_ >= settings_.hello_attempts)
      return SetState(ConnectionState::kClosed, CloseReason::kNoAnswer);
    return SendHandshake(now_ns);
  }
  if (state_ != ConnectionState::kConnected) return;
  const protocol::Welcome& w = *welcome_;
  if (now_ns - last_received_ns_ >= w.drop_after_ms * kMs)
    return SetState(ConnectionState::kClosed, CloseReason::kTimeout);
  const bool alive = control_.Retransmit(now_ns, [&](uint32_t, std::span<const uint8_t> bytes) {
    if (SendOut(bytes)) {
      ++counters_.datagrams_sent;
      counters_.bytes_sent += bytes.size();
      last_sent_ns_ = now_ns;
    }
  });
  counters_.control_retransmissions = static_cast<uint64_t>(control_.retransmissions());
  if (!alive) return SetState(ConnectionState::kClosed, CloseReason::kControlLost);
  RequestMissingChunks(now_ns);
  if (ack_owed_) {
    out_.message = protocol::Pong{0};  // carries the acknowledgement
    SendUnreliable(now_ns);
  } else if (now_ns - last_sent_ns_ >= w.ping_interval_ms * kMs) {
    out_.message = protocol::Ping{};
    SendUnreliable(now_ns);
  }
}

int64_t Connection::next_poll_ns() const {
  int64_t next = last_now_ns_ + kMaxPollGapNs;
  if (state_ == ConnectionState::kHelloSent || state_ == ConnectionState::kConnectSent)
    next = std::min(next, next_handshake_ns_);
  if (goodbyes_left_ > 0) next = std::min(next, next_goodbye_ns_);
  if (ack_owed_) next = last_now_ns_;
  return next;
}

uint32_t Connection::SendPose(const protocol::ProbePose& pose, int64_t now_ns) {
  if (state_ != ConnectionState::kConnected) return 0;
  last_now_ns_ = now_ns;
  const uint32_t sequence = ++sequence_[static_cast<size_t>(wire::Channel::Probe)];
  out_.message = pose;
  Transmit(wire::Channel::Probe, sequence, now_ns);
  const size_t slot = sequence % kPoseHistory;
  pose_sent_ns_[slot] = now_ns;
  pose_sequence_of_slot_[slot] = sequence;
  ++counters_.poses_sent;
  return sequence;
}

uint32_t Connection::SendCommand(wire::CommandKind kind, std::string_view argument,
                                 int64_t now_ns) {
  protocol::Command& c = out_.message.emplace<protocol::Command>();
  c.command_id = next_command_id_;
  c.kind = kind;
  if (!c.argument.Assign(argument)) return 0;
  if (!SendReliable(now_ns)) return 0;
  return next_command_id_++;
}

bool Connection::Subscribe(std::span<const wire::StreamRate> streams, int64_t now_ns) {
  protocol::Subscribe& s = out_.message.emplace<protocol::Subscribe>();
  if (!s.streams.Assign(streams)) return false;
  return SendReliable(now_ns);
}

void Connection::Close(int64_t now_ns) {
  last_now_ns_ = now_ns;
  const bool talked = state_ == ConnectionState::kConnected;
  if (state_ != ConnectionState::kClosed)
    SetState(ConnectionState::kClosed, CloseReason::kClientGoodbye);
  if (!talked) return;
  goodbyes_left_ = wire::kGoodbyeCount;
  next_goodbye_ns_ = now_ns;
  Poll(now_ns);
}

std::span<const float> Connection::frame_positions() const {
  return frames_ ? frames_->positions() : std::span<const float>();
}

std::vector<protocol::ProxyState> Connection::proxy_states(uint64_t max_age_ticks) const {
  std::vector<protocol::ProxyState> states;
  if (!proxy_) return states;
  for (const std::optional<protocol::ProxyState>& p : proxies_)
    if (p && p->sim_tick + max_age_ticks >= proxy_->sim_tick) states.push_back(*p);
  return states;
}

uint32_t Connection::newest_frame() const { return frames_ ? frames_->newest_frame() : 0; }

uint64_t Connection::frames_seen() const {
  if (!first_frame_ || !frames_->any()) return 0;
  return static_cast<uint32_t>(frames_->newest_frame() - *first_frame_) + 1u;
}

}  // namespace hapfem::client
