#pragma once
// One client session as the network thread keeps it (docs/PROTOCOL.md section 5): who it is,
// what it was granted, the envelope state of both directions, its reliable control channel,
// its stream schedules and its counters. Network thread only.

#include <array>
#include <cstdint>
#include <string>

#include <asio/ip/udp.hpp>

#include "protocol/clock_sync.h"
#include "protocol/control_channel.h"
#include "protocol/messages.h"
#include "protocol/sealing.h"
#include "server/cookie_jar.h"
#include "server/force_guard.h"
#include "server/key_ring.h"
#include "server/mesh_transfer.h"
#include "server/rate_limiter.h"
#include "server/stream_schedule.h"
#include "solver/proxy_contact.h"

namespace hapfem::server {

using protocol::ControlReceiver;
using protocol::ControlSender;
using protocol::SequenceNewer;

/// The Welcome's Control sequence (the stateless Challenge was 1). In the sealed mode it is
/// sealed as a handshake, also when it is repeated: the client has no session keys before it
/// reads the server's public key in it.
inline constexpr uint32_t kWelcomeSequence = 2;

/// Per-session datagram counts (the /metrics labels them by session).
struct SessionCounters {
  uint64_t received = 0, sent = 0, bytes_in = 0, bytes_out = 0;
  uint64_t poses = 0;            // probe poses applied
  uint64_t poses_lost = 0;       // gaps in the probe sequence
  uint64_t poses_reordered = 0;  // older than the newest applied (dropped)
};

struct Session {
  uint64_t id = 0;
  asio::ip::udp::endpoint peer;
  Cookie cookie{};
  wire::Role role = wire::Role::Observer;
  std::string name;
  uint32_t commands = 0;     // the commands it may send (AuthoritySettings::Bit), fixed at Connect
  int probe_slot = -1;       // the simulation's probe slot, for sessions that send poses
  ForceGuardSettings guard;  // the server's force limits, clamped to the device's
  ProbeCoupling coupling;    // the server's coupling gains, clamped to the device's
  double max_stiffness_n_per_m = 0.0;  // the device's

  // Envelope state.
  std::array<uint32_t, wire::kChannelCount>
      sent_sequence{};                 // per channel, the last sent (Control: see control)
  protocol::Envelope newest_received;  // for the echo fields
  int64_t newest_received_ns = 0;
  protocol::ClockSync clock;
  ControlSender control{kWelcomeSequence};
  ControlReceiver control_in;

  int64_t last_received_ns = 0, last_sent_ns = 0;
  bool warned_silent = false;

  // The sealed mode: the key its handshake opened with (the shared one or its client's), the
  // session's keys and counters, and the server's public key for it.
  const KeyRing::Entry* key = nullptr;
  protocol::SessionSealer sealer;
  protocol::PublicKey public_key{};
  uint32_t newest_pose_sequence = 0;
  int64_t newest_pose_ns = 0;         // when the newest pose (or, before one, the Connect) came
  uint32_t newest_answered_pose = 0;  // the newest pose a contact model was sent for

  // Streams.
  StreamSchedule streams;  // the granted rates and when each timed stream is next due
  uint32_t frame_id = 0;
  uint64_t body_resets_reported = 0;  // TickOutput::body_resets as of the last contact model
  MeshTransfer mesh;                  // the mesh chunks still to send

  // Leaving: Goodbye is sent wire::kGoodbyeCount times, kGoodbyeSpacingNs apart, then the
  // session is removed.
  int goodbyes_left = 0;
  int64_t next_goodbye_ns = 0;
  wire::GoodbyeReason goodbye_reason = wire::GoodbyeReason::ClientQuit;
  bool closing() const { return goodbyes_left > 0; }

  // A reliable Control datagram was processed and nothing has carried its acknowledgement yet:
  // a Pong(0) does within a millisecond or so (docs/PROTOCOL.md section 4). 0: none owed.
  int64_t ack_owed_since_ns = 0;
  // Errors to this client: one per error code per 2 s at most (docs/PROTOCOL.md section 4).
  std::array<int64_t, 8> next_error_ns{INT64_MIN, INT64_MIN, INT64_MIN, INT64_MIN,
                                       INT64_MIN, INT64_MIN, INT64_MIN, INT64_MIN};
  BucketLevel command_rate;   // its commands (authority.commands_per_s)
  BucketLevel packet_budget;  // its datagrams (sessions.session_packets_per_s)
  ByteBudget bulk_budget;     // bytes of frames and mesh chunks to it (session_bytes_per_s)
  SessionCounters counters;
};

}  // namespace hapfem::server
