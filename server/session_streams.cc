// SessionManager, output side: what is sent after every tick and on the housekeeping timer.
#include <spdlog/spdlog.h>

#include <algorithm>

#include "protocol/chunking.h"
#include "server/session_manager.h"
#include "server/wire_convert.h"

namespace hapfem::server {
namespace {

constexpr int64_t kErrorSpacingNs = 2'000'000'000;  // one Error per 2 s per session
constexpr int64_t kAckDelayNs = 1'000'000;          // a Pong carries an owed ack after this
constexpr int64_t kShutdownRampTimeoutNs = 500'000'000;

}  // namespace

std::span<const uint8_t> SessionManager::Sealed(Session* s, std::span<const uint8_t> plain,
                                                SealWith seal) {
  if (keys_.empty() || plain.empty()) return plain;
  if (seal == SealWith::kHandshakeKey) {
    // A session's Welcome under the key its handshake opened with; an answer before the
    // session under the key of the datagram it answers.
    const KeyRing::Entry* key = s ? s->key : handshake_key_;
    return key ? key->sealer.Seal(plain, sealed_) : std::span<const uint8_t>();
  }
  return s->sealer.Seal(plain, sealed_);
}

void SessionManager::SendBytes(Session* s, std::span<const uint8_t> plain, int64_t now_ns,
                               SealWith seal) {
  const std::span<const uint8_t> bytes = Sealed(s, plain, seal);
  if (bytes.empty() || !sink_->Send(s->peer, bytes)) {
    ++counters_.send_failures;
    return;
  }
  ++counters_.sent;
  counters_.bytes_out += bytes.size();
  ++s->counters.sent;
  s->counters.bytes_out += bytes.size();
  s->last_sent_ns = now_ns;
  s->ack_owed_since_ns = 0;  // every datagram carries control_ack
}

void SessionManager::FillEnvelope(Session* s, wire::Channel channel, uint32_t sequence,
                                  int64_t now_ns) {
  protocol::Envelope& e = out_.envelope;
  e.version = wire::kProtocolVersion;
  e.session_id = s->id;
  e.channel = channel;
  e.sequence = sequence;
  e.send_time_ns = now_ns;
  e.echo_channel = s->newest_received.channel;
  e.echo_sequence = s->newest_received.sequence;
  e.echo_send_time_ns = s->newest_received.send_time_ns;
  e.echo_hold_ns = now_ns - s->newest_received_ns;
  e.control_ack = s->control_in.ack();
}

void SessionManager::Transmit(Session* s, wire::Channel channel, int64_t now_ns) {
  // Unreliable Control datagrams repeat the newest reliable sequence (docs/PROTOCOL.md 4).
  FillEnvelope(s, channel,
               channel == wire::Channel::Control ? s->control.newest_sequence()
                                                 : ++s->sent_sequence[static_cast<size_t>(channel)],
               now_ns);
  const std::span<const uint8_t> bytes = encoder_.Encode(out_);
  if (!bytes.empty()) SendBytes(s, bytes, now_ns);
}

bool SessionManager::TransmitReliable(Session* s, int64_t now_ns) {
  if (s->control.window_full()) {
    Log(spdlog::level::warn, "session " + std::to_string(s->id) +
                                 ": control window full, a reliable message was not sent");
    return false;
  }
  const uint32_t sequence = s->control.next_sequence();
  FillEnvelope(s, wire::Channel::Control, sequence, now_ns);
  const std::span<const uint8_t> bytes = encoder_.Encode(out_);
  if (bytes.empty()) return false;
  const int64_t timeout_ns = s->clock.valid() ? 2 * s->clock.smoothed_rtt_ns() : 0;
  s->control.Keep(bytes, now_ns, timeout_ns);
  SendBytes(s, bytes, now_ns, SealingOfControl(sequence));
  return true;
}

void SessionManager::SendError(Session* s, wire::ErrorCode code, const std::string& detail,
                               wire::Channel channel, uint32_t sequence, int64_t now_ns) {
  int64_t& next = s->next_error_ns[static_cast<size_t>(code) % s->next_error_ns.size()];
  if (now_ns < next) {
    ++counters_.errors_withheld;
    return;
  }
  next = now_ns + kErrorSpacingNs;
  ++counters_.errors_sent;
  auto& e = Compose<protocol::Error>();
  e.code = code;
  e.detail.Assign(detail.substr(0, protocol::kMaxDetailBytes));
  e.offending_channel = channel;
  e.offending_sequence = sequence;
  TransmitReliable(s, now_ns);
}

void SessionManager::SendResult(uint64_t session_id, uint32_t command_id, wire::ErrorCode error,
                                const std::string& detail, int64_t now_ns) {
  Session* const s = sessions_.Find(session_id);
  if (!s || s->closing()) return;
  auto& r = Compose<protocol::CommandResult>();
  r.command_id = command_id;
  r.error = error;
  r.detail.Assign(detail.substr(0, protocol::kMaxDetailBytes));
  TransmitReliable(s, now_ns);
}

// ------------------------------------------------------------------ every tick

void SessionManager::Service(int64_t now_ns) {
  if (sim_->outputs().Update()) {
    tick_ = sim_->outputs().read_slot();
    if (tick_.scene != scene_) {
      scene_ = tick_.scene;
      frames_ = tick_.frames;
      spread_watch_.Reset();
      Log(spdlog::level::info, "now simulating " + scene_->description());
      for (const std::string& note : scene_->scene().notes)
        Log(spdlog::level::info, "scene: " + note);
      for (const std::string& warning : scene_->scene().warnings)
        Log(spdlog::level::warn, "scene: " + warning);
    }
    if (auto crossing = spread_watch_.Update(tick_.rotation_spread_rad,
                                             scene_->scene().config.group_rotation_tolerance_rad,
                                             scene_->num_groups())) {
      Log(crossing->above ? spdlog::level::warn : spdlog::level::info, std::move(crossing->line));
    }
    // Replaced scenes come back from the simulation; delete them once no output refers to
    // them (the newest output names the current scene, and outputs only move forward).
    while (std::optional<std::unique_ptr<SceneRuntime>> old = sim_->retired().TryPop())
      retired_.push_back(std::move(*old));
    std::erase_if(retired_,
                  [&](const std::unique_ptr<SceneRuntime>& r) { return &r->model() != scene_; });
    broker_.Applied(tick_.commands_applied, now_ns);
    SendTickStreams(now_ns);
  }
  Housekeep(now_ns);
}

void SessionManager::SendTickStreams(int64_t now_ns) {
  bool frame_taken = false;
  for (auto& [id, s] : sessions_) {
    if (s.closing()) continue;
    if (s.probe_slot >= 0 && s.streams.TakeDue(wire::Stream::ContactModels, now_ns)) {
      const ProbeOutput& p = tick_.probes[s.probe_slot];
      if (p.session_id == s.id && p.pose_sequence != 0) SendContactModel(&s, p, now_ns);
    }
    if (s.streams.TakeDue(wire::Stream::ProxyStates, now_ns)) SendProxyStates(&s, now_ns);
    if (s.streams.TakeDue(wire::Stream::VertexFrames, now_ns)) {
      if (!frame_taken) {
        frames_->Update();  // this thread is the buffer's only reader
        frame_taken = true;
      }
      const SurfaceFrame& frame = frames_->read_slot();
      if (frame.tick >= 0) SendFrame(&s, frame, now_ns);
    }
    if (s.streams.TakeDue(wire::Stream::Stats, now_ns)) SendStats(&s, now_ns);
    SendMeshChunks(&s, now_ns);
  }
}

void SessionManager::SendContactModel(Session* s, const ProbeOutput& p, int64_t now_ns) {
  // The first model computed at a pose: how long that pose waited for its answer.
  if (s->newest_answered_pose == 0 || SequenceNewer(p.pose_sequence, s->newest_answered_pose)) {
    pose_to_force_.Record(now_ns - p.pose_received_ns);
    s->newest_answered_pose = p.pose_sequence;
  }
  auto& m = Compose<protocol::ContactModel>();
  m.probe_id = static_cast<uint8_t>(s->probe_slot);
  m.pose_sequence = p.pose_sequence;
  m.pose = ToWire(p.position_m, p.orientation);
  m.force_n = ToWire(p.force_n);
  m.torque_n_m = ToWire(p.torque_n_m);
  m.stiffness_n_per_m = ToWire(p.stiffness_n_per_m);
  for (int k = 0; k < p.contact.reported; ++k) {
    const ContactReport& c = p.contact.contacts[k];
    m.contacts.PushBack(wire::Contact(ToWire(c.point_m), ToWire(c.normal),
                                      static_cast<float>(c.gap_m), ToWire(c.compliance_m_per_n)));
  }
  // The model knows every contact within the margin of the proxy.
  m.validity_radius_m = static_cast<float>(config_.contact.margin_m);
  m.valid_for_ns = static_cast<uint32_t>(config_.probe.model_valid_for_ms * 1'000'000);
  m.flags = p.flags;
  // A reset in a tick whose output this thread skipped is still reported, on the next model.
  if (tick_.body_resets != s->body_resets_reported) {
    m.flags |= static_cast<uint32_t>(wire::ContactFlags::ResetHappened);
    s->body_resets_reported = tick_.body_resets;
  }
  m.sim_tick = static_cast<uint64_t>(tick_.tick);
  Transmit(s, wire::Channel::Contact, now_ns);
}

void SessionManager::SendProxyStates(Session* s, int64_t now_ns) {
  for (int slot = 0; slot < kMaxProbes; ++slot) {
    const ProbeOutput& p = tick_.probes[slot];
    if (p.session_id == 0 || p.pose_sequence == 0) continue;
    auto& m = Compose<protocol::ProxyState>();
    m.probe_id = static_cast<uint8_t>(slot);
    m.pose = ToWire(p.contact.proxy_position_m, p.contact.proxy_orientation);
    m.linear_velocity_m_per_s = ToWire(p.contact.proxy_velocity_m_per_s);
    m.in_contact = p.contact.contact_count > 0;
    m.sim_tick = static_cast<uint64_t>(tick_.tick);
    Transmit(s, wire::Channel::Proxy, now_ns);
  }
}

bool SessionManager::BulkBudgetLeft(Session* s, int64_t now_ns) {
  const double rate = config_.sessions.session_bytes_per_s;
  return s->bulk_budget.HasRoom(rate, rate / 4, now_ns);
}

void SessionManager::SendFrame(Session* s, const SurfaceFrame& frame, int64_t now_ns) {
  if (!BulkBudgetLeft(s, now_ns)) {
    ++counters_.frames_over_budget;  // the whole frame, so that the ones sent are complete
    return;
  }
  const uint64_t bytes_before = s->counters.bytes_out;
  const wire::VertexEncoding encoding =
      config_.frames.quantized ? wire::VertexEncoding::Quantized16 : wire::VertexEncoding::Float32;
  const int vertices = static_cast<int>(frame.positions_m.size() / 3);
  const int chunks = protocol::ChunkCount(vertices, protocol::VerticesPerChunk(encoding));
  ++s->frame_id;
  for (int i = 0; i < chunks; ++i) {
    auto& c = Compose<protocol::VertexFrameChunk>();
    c.object_id = scene_->summary().object_id;
    c.mesh_version = scene_->summary().mesh_version;
    c.frame_id = s->frame_id;
    c.sim_tick = static_cast<uint64_t>(frame.tick);
    protocol::FillVertexFrameChunk(frame.positions_m, encoding, frame.bounds, i, &c);
    Transmit(s, wire::Channel::Frames, now_ns);
  }
  s->bulk_budget.Spend(s->counters.bytes_out - bytes_before);
}

void SessionManager::SendStats(Session* s, int64_t now_ns) {
  const LoopMetrics& m = sim_->metrics();
  auto& st = Compose<protocol::Stats>();
  st.sim_tick = static_cast<uint64_t>(std::max<int64_t>(0, tick_.tick));
  st.step_ms_median = static_cast<float>(1e-6 * m.step_time.QuantileNs(0.5));
  st.step_ms_p99 = static_cast<float>(1e-6 * m.step_time.QuantileNs(0.99));
  st.step_ms_max = static_cast<float>(1e-6 * m.step_time.max_ns());
  // The tick's own accounting (the loop's counters may already be a tick further).
  st.ticks_run = static_cast<uint64_t>(tick_.ticks_run);
  st.ticks_missed = static_cast<uint64_t>(tick_.ticks_missed);
  st.resets = static_cast<uint64_t>(m.resets.load(std::memory_order_relaxed));
  st.sessions = static_cast<uint16_t>(sessions_.size());
  st.datagrams_received = counters_.received;
  st.datagrams_sent = counters_.sent;
  st.datagrams_dropped = counters_.total_dropped();
  st.rotation_spread_rad = static_cast<float>(tick_.rotation_spread_rad);
  Transmit(s, wire::Channel::Stats, now_ns);
}

void SessionManager::SendMeshChunks(Session* s, int64_t now_ns) {
  if (s->mesh.pending() == 0) return;
  if (s->mesh.mesh_version() != scene_->summary().mesh_version) {
    // The scene changed under the transfer: the client asks again for the new mesh.
    s->mesh.Forget(scene_->summary().mesh_version);
    return;
  }
  for (int budget = config_.frames.max_chunks_per_tick; budget > 0 && BulkBudgetLeft(s, now_ns);
       --budget) {
    const std::optional<MeshTransfer::Chunk> chunk = s->mesh.Take();
    if (!chunk) return;
    const uint64_t bytes_before = s->counters.bytes_out;
    auto& c = Compose<protocol::MeshChunk>();
    c.object_id = scene_->summary().object_id;
    c.mesh_version = scene_->summary().mesh_version;
    protocol::FillMeshChunk(chunk->part, scene_->frames().Part(chunk->part), chunk->index, &c);
    Transmit(s, wire::Channel::Mesh, now_ns);
    s->bulk_budget.Spend(s->counters.bytes_out - bytes_before);
  }
}

// ------------------------------------------------------------------ housekeeping

void SessionManager::Housekeep(int64_t now_ns) {
  // The one place a recording's limits and its session's leaving stop it (a stop the command
  // queue refuses is tried again on the next pass).
  broker_.Service(now_ns, [this](uint64_t id) { return sessions_.Find(id) != nullptr; });
  const SessionSettings& cfg = config_.sessions;
  std::vector<uint64_t> finished;
  for (auto& entry : sessions_) {
    const uint64_t id = entry.first;
    Session& s = entry.second;  // a name of its own: lambdas below capture it
    if (s.closing()) {
      if (now_ns >= s.next_goodbye_ns) {
        Compose<protocol::Goodbye>().reason = s.goodbye_reason;
        Transmit(&s, wire::Channel::Control, now_ns);
        s.next_goodbye_ns = now_ns + wire::kGoodbyeSpacingNs;
        if (--s.goodbyes_left == 0) finished.push_back(id);
      }
      continue;
    }
    const int64_t silent_ns = now_ns - s.last_received_ns;
    if (silent_ns > cfg.drop_after_ms * 1'000'000LL) {
      ++counters_.sessions_timed_out;
      Log(spdlog::level::warn, "session " + std::to_string(id) + " silent for " +
                                   std::to_string(silent_ns / 1'000'000) + " ms: dropped");
      StartClosing(&s, wire::GoodbyeReason::Timeout, now_ns);
      continue;
    }
    // A probe is for poses: a session holding one without sending them gives it up.
    if (s.probe_slot >= 0 && now_ns - s.newest_pose_ns > cfg.probe_idle_ms * 1'000'000LL) {
      ++counters_.probes_idle;
      Log(spdlog::level::warn, "session " + std::to_string(id) + " sent no pose for " +
                                   std::to_string((now_ns - s.newest_pose_ns) / 1'000'000) +
                                   " ms: its probe is freed and the session dropped");
      StartClosing(&s, wire::GoodbyeReason::Timeout, now_ns);
      continue;
    }
    if (silent_ns > cfg.warn_after_ms * 1'000'000LL && !s.warned_silent) {
      s.warned_silent = true;
      Log(spdlog::level::warn, "session " + std::to_string(id) + " silent for " +
                                   std::to_string(silent_ns / 1'000'000) + " ms");
    }
    const int64_t before = s.control.retransmissions();
    if (!s.control.Retransmit(now_ns, [&](uint32_t sequence, std::span<const uint8_t> b) {
          SendBytes(&s, b, now_ns, SealingOfControl(sequence));
        })) {
      Log(spdlog::level::warn,
          "session " + std::to_string(id) + ": a control message was never acknowledged: dropped");
      StartClosing(&s, wire::GoodbyeReason::Timeout, now_ns);
      continue;
    }
    counters_.retransmissions += static_cast<uint64_t>(s.control.retransmissions() - before);
    if (s.ack_owed_since_ns != 0 && now_ns - s.ack_owed_since_ns >= kAckDelayNs) {
      Compose<protocol::Pong>().ping_sequence = 0;  // carries the acknowledgement
      Transmit(&s, wire::Channel::Control, now_ns);
    }
    if (now_ns - s.last_sent_ns > cfg.ping_interval_ms * 1'000'000LL) {
      Compose<protocol::Ping>();
      Transmit(&s, wire::Channel::Control, now_ns);
    }
  }
  for (uint64_t id : finished) Remove(id);

  // Shutting down: once the forces are at zero (or the ramp took too long), say goodbye.
  if (shutting_down_ && !goodbyes_started_ &&
      (tick_.shut_down || now_ns - shutdown_started_ns_ > kShutdownRampTimeoutNs)) {
    goodbyes_started_ = true;
    for (auto& [id, s] : sessions_)
      if (!s.closing()) StartClosing(&s, wire::GoodbyeReason::ServerShutdown, now_ns);
  }
}

void SessionManager::StartClosing(Session* s, wire::GoodbyeReason reason, int64_t now_ns) {
  s->goodbyes_left = wire::kGoodbyeCount;
  s->next_goodbye_ns = now_ns;
  s->goodbye_reason = reason;
  PublishFreeSlot(sessions_.ReleaseProbe(s));
}

void SessionManager::Remove(uint64_t session_id) { PublishFreeSlot(sessions_.Remove(session_id)); }

void SessionManager::PublishFreeSlot(int slot) {
  if (slot < 0) return;
  sim_->probe_slot(slot).write_slot() = ProbeInput();  // session 0: the slot is free
  sim_->probe_slot(slot).Publish();
}

void SessionManager::BeginShutdown(int64_t now_ns) {
  if (shutting_down_) return;
  shutting_down_ = true;
  shutdown_started_ns_ = now_ns;
  if (!broker_.BeginShutdown())
    Log(spdlog::level::warn, "shutdown: command queue full; goodbyes after the ramp timeout");
  Log(spdlog::level::info, "shutting down: ramping forces to zero");
}

bool SessionManager::shutdown_complete() const { return goodbyes_started_ && sessions_.empty(); }

}  // namespace hapfem::server
