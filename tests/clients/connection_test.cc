// Connection against a scripted server on simulated time: no sockets, no threads; every
// datagram the client sends is decoded and checked, every one the server "sends" is encoded
// with the protocol library.
#include "clients/connection.h"

#include <gtest/gtest.h>

#include <vector>

namespace hapfem::client {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr uint64_t kSession = 0x1234;

class ScriptedServer {
 public:
  // What the client sent, decoded.
  std::vector<protocol::Datagram> received;
  Connection::Send Sink() {
    return [this](std::span<const uint8_t> bytes) {
      // Copied into an aligned buffer, as a socket's receiver would have it.
      const std::vector<uint8_t> copy(bytes.begin(), bytes.end());
      protocol::Datagram d;
      EXPECT_TRUE(protocol::Decode(copy, &d).ok());
      received.push_back(d);
      return true;
    };
  }
  // A datagram from the server.
  std::vector<uint8_t> Make(wire::Channel channel, uint32_t sequence, const protocol::Message& m,
                            int64_t now_ns, uint32_t control_ack = 0) {
    protocol::Datagram d;
    d.envelope.session_id = kSession;
    d.envelope.channel = channel;
    d.envelope.sequence = sequence;
    d.envelope.send_time_ns = now_ns;
    d.envelope.control_ack = control_ack;
    if (!received.empty()) {
      d.envelope.echo_channel = received.back().envelope.channel;
      d.envelope.echo_sequence = received.back().envelope.sequence;
      d.envelope.echo_send_time_ns = received.back().envelope.send_time_ns;
    }
    d.message = m;
    const std::span<const uint8_t> bytes = encoder_.Encode(d);
    return {bytes.begin(), bytes.end()};
  }
  template <typename M>
  int Count() const {
    int n = 0;
    for (const protocol::Datagram& d : received) n += std::holds_alternative<M>(d.message);
    return n;
  }

 private:
  protocol::Encoder encoder_;
};

// Messages with a pose need a unit quaternion to decode.
protocol::ContactModel AModel() {
  protocol::ContactModel m;
  m.pose = wire::Pose(wire::Vec3(0, 0, 0), wire::Quat(1, 0, 0, 0));
  return m;
}
protocol::ProbePose APose() {
  protocol::ProbePose p;
  p.pose = wire::Pose(wire::Vec3(0, 0, 0), wire::Quat(1, 0, 0, 0));
  return p;
}

protocol::Welcome AWelcome() {
  protocol::Welcome w;
  w.session_id = kSession;
  w.tick_rate_hz = 1000;
  w.object.object_id = 1;
  w.object.mesh_version = 1;
  w.object.vertex_count = 100;
  w.object.triangle_count = 196;
  w.ping_interval_ms = 1000;
  w.warn_after_ms = 3000;
  w.drop_after_ms = 10000;
  return w;
}

// Hello -> Challenge -> Connect -> Welcome at t = 0..3 ms.
void Handshake(Connection* c, ScriptedServer* server) {
  c->Start(0);
  ASSERT_EQ(server->Count<protocol::Hello>(), 1);
  protocol::Challenge challenge;
  challenge.cookie.Assign(std::vector<uint8_t>(32, 7));
  challenge.cookie_lifetime_ms = 5000;
  c->Receive(server->Make(wire::Channel::Control, 1, challenge, 1 * kMs), 1 * kMs);
  ASSERT_EQ(server->Count<protocol::Connect>(), 1);
  c->Receive(server->Make(wire::Channel::Control, 2, AWelcome(), 2 * kMs, 2), 2 * kMs);
  ASSERT_EQ(c->state(), ConnectionState::kConnected);
}

TEST(ConnectionTest, HandshakeIsHelloOfAtLeast256BytesThenConnectWithTheCookie) {
  ScriptedServer server;
  Connection c({}, {}, server.Sink());
  Handshake(&c, &server);
  protocol::Encoder encoder;
  EXPECT_GE(encoder.Encode(server.received[0]).size(), 256u);
  const auto& connect = std::get<protocol::Connect>(server.received[1].message);
  EXPECT_EQ(connect.cookie.size(), 32u);
  EXPECT_EQ(connect.cookie[0], 7);
  EXPECT_EQ(server.received[0].envelope.sequence, 1u);
  EXPECT_EQ(server.received[1].envelope.sequence, 2u);
  // The Welcome is acknowledged within the next poll (a Pong carrying control_ack = 2).
  c.Poll(2 * kMs);
  EXPECT_EQ(server.received.back().envelope.control_ack, 2u);
  EXPECT_EQ(server.received.back().envelope.session_id, kSession);
  EXPECT_TRUE(std::holds_alternative<protocol::Pong>(server.received.back().message));
}

// A Challenge that answers a Hello sent before this handshake began (replayed, or delayed) is
// ignored; a Reject of the cookie (a stale Challenge got through, or the server restarted)
// starts the handshake over instead of giving up.
TEST(ConnectionTest, AStaleChallengeIsIgnoredAndARejectedCookieStartsOver) {
  ScriptedServer server;
  Connection c({}, {}, server.Sink());
  c.Start(100 * kMs);
  ASSERT_EQ(server.Count<protocol::Hello>(), 1);
  EXPECT_GT(std::get<protocol::Hello>(server.received[0].message).sent_unix_ms, 0u);
  protocol::Challenge challenge;
  challenge.cookie.Assign(std::vector<uint8_t>(32, 7));
  challenge.cookie_lifetime_ms = 5000;
  protocol::Datagram stale;
  stale.envelope.channel = wire::Channel::Control;
  stale.envelope.sequence = 1;
  stale.envelope.echo_channel = wire::Channel::Control;
  stale.envelope.echo_sequence = 1;
  stale.envelope.echo_send_time_ns = 50 * kMs;  // a Hello of before this handshake
  stale.message = challenge;
  protocol::Encoder encoder;
  const std::span<const uint8_t> stale_bytes = encoder.Encode(stale);
  c.Receive(std::vector<uint8_t>(stale_bytes.begin(), stale_bytes.end()), 101 * kMs);
  EXPECT_EQ(c.state(), ConnectionState::kHelloSent);
  EXPECT_EQ(server.Count<protocol::Connect>(), 0);

  c.Receive(server.Make(wire::Channel::Control, 1, challenge, 102 * kMs), 102 * kMs);
  ASSERT_EQ(server.Count<protocol::Connect>(), 1);
  protocol::Reject expired;
  expired.reason = wire::RejectReason::CookieExpired;
  c.Receive(server.Make(wire::Channel::Control, 1, expired, 103 * kMs), 103 * kMs);
  EXPECT_EQ(c.state(), ConnectionState::kHelloSent);
  EXPECT_EQ(server.Count<protocol::Hello>(), 2);  // started over
  // A Reject of another reason ends it.
  c.Receive(server.Make(wire::Channel::Control, 1, challenge, 104 * kMs), 104 * kMs);
  protocol::Reject full;
  full.reason = wire::RejectReason::ServerFull;
  c.Receive(server.Make(wire::Channel::Control, 1, full, 105 * kMs), 105 * kMs);
  EXPECT_EQ(c.state(), ConnectionState::kClosed);
  EXPECT_EQ(c.close_reason(), CloseReason::kRejected);
}

TEST(ConnectionTest, AnUnansweredHelloIsRetriedThenGivenUp) {
  ScriptedServer server;
  ConnectionSettings s;
  s.hello_attempts = 4;
  s.hello_interval_ms = 250;
  Connection c(s, {}, server.Sink());
  c.Start(0);
  for (int64_t t = 0; t <= 2000 * kMs; t += kMs) c.Poll(t);
  EXPECT_EQ(server.Count<protocol::Hello>(), 4);
  EXPECT_EQ(c.state(), ConnectionState::kClosed);
  EXPECT_EQ(c.close_reason(), CloseReason::kNoAnswer);
}

TEST(ConnectionTest, AReliableRequestIsRetransmittedUntilAcknowledged) {
  ScriptedServer server;
  Connection c({}, {}, server.Sink());
  Handshake(&c, &server);
  const uint32_t id = c.SendCommand(wire::CommandKind::Pause, "", 3 * kMs);
  ASSERT_GT(id, 0u);
  const uint32_t sequence = server.received.back().envelope.sequence;
  EXPECT_EQ(sequence, 3u);  // Hello 1, Connect 2
  // Not acknowledged: sent again after 20 ms, then after 40 ms more (the timeout doubles).
  for (int64_t t = 3 * kMs; t <= 70 * kMs; t += kMs) c.Poll(t);
  EXPECT_EQ(server.Count<protocol::Command>(), 3);
  // Acknowledged (and answered): never again.
  protocol::CommandResult result;
  result.command_id = id;
  c.Receive(server.Make(wire::Channel::Control, 3, result, 71 * kMs, sequence), 71 * kMs);
  for (int64_t t = 71 * kMs; t <= 2000 * kMs; t += kMs) c.Poll(t);
  EXPECT_EQ(server.Count<protocol::Command>(), 3);
}

// Karn's rule: a reliable Control datagram may be a retransmission whose echo describes its
// first sending; the round trip is measured from the others only.
TEST(ConnectionTest, TheRoundTripIsNotMeasuredFromReliableControlDatagrams) {
  ScriptedServer server;
  Connection c({}, {}, server.Sink());
  Handshake(&c, &server);  // the Challenge's echo: 1 ms
  ASSERT_TRUE(c.clock().valid());
  const int64_t rtt_ns = c.clock().smoothed_rtt_ns();
  ASSERT_LE(rtt_ns, 1 * kMs);
  // A CommandResult the server first sent at 3 ms, echoing the Connect, arriving at 400 ms
  // (its first copy lost): no sample.
  const uint32_t id = c.SendCommand(wire::CommandKind::Pause, "", 3 * kMs);
  protocol::CommandResult result;
  result.command_id = id;
  server.received.pop_back();  // the echo is of the Connect, as first sent
  c.Receive(server.Make(wire::Channel::Control, 3, result, 3 * kMs, 3), 400 * kMs);
  EXPECT_EQ(c.clock().smoothed_rtt_ns(), rtt_ns);
  // A Pong at 402 ms echoing the datagram the client sent at 400 ms: a sample of 2 ms.
  c.Poll(400 * kMs);
  c.Receive(server.Make(wire::Channel::Control, 3, protocol::Pong{0}, 401 * kMs, 3), 402 * kMs);
  EXPECT_GT(c.clock().smoothed_rtt_ns(), rtt_ns);
  EXPECT_LT(c.clock().smoothed_rtt_ns(), 3 * kMs);
}

TEST(ConnectionTest, AStreamCountsLossAndReorderingAndKeepsTheNewest) {
  ScriptedServer server;
  Connection c({}, {}, server.Sink());
  Handshake(&c, &server);
  protocol::ContactModel m = AModel();
  const auto model = [&](uint32_t sequence, float force) {
    m.force_n = wire::Vec3(0, 0, force);
    m.valid_for_ns = 3 * kMs;
    c.Receive(server.Make(wire::Channel::Contact, sequence, m, 10 * kMs), 10 * kMs);
  };
  model(1, 1.0f);
  model(2, 2.0f);
  model(5, 5.0f);  // 3 and 4 lost...
  model(4, 4.0f);  // ...4 came late: reordered, not lost, and not newer than 5
  const ChannelCounts& counts = c.counters().channels[static_cast<size_t>(wire::Channel::Contact)];
  EXPECT_EQ(counts.received, 4u);
  EXPECT_EQ(counts.lost, 1u);
  EXPECT_EQ(counts.reordered, 1u);
  ASSERT_TRUE(c.contact_model());
  EXPECT_EQ(c.contact_model()->model.force_n.z(), 5.0f);
  EXPECT_EQ(c.contact_model()->sequence, 5u);
}

TEST(ConnectionTest, PoseLatencyIsFromThePoseToTheFirstModelThatEchoesIt) {
  ScriptedServer server;
  std::vector<std::pair<uint32_t, int64_t>> answered;
  ConnectionEvents events;
  events.on_pose_answered = [&](uint32_t pose, int64_t ns) { answered.emplace_back(pose, ns); };
  Connection c({}, events, server.Sink());
  Handshake(&c, &server);
  const uint32_t first = c.SendPose(APose(), 10 * kMs);
  const uint32_t second = c.SendPose(APose(), 11 * kMs);
  protocol::ContactModel m = AModel();
  m.pose_sequence = second;
  c.Receive(server.Make(wire::Channel::Contact, 1, m, 12 * kMs), 12 * kMs + 500'000);
  m.pose_sequence = second;  // the same pose again: no second latency
  c.Receive(server.Make(wire::Channel::Contact, 2, m, 13 * kMs), 13 * kMs);
  m.pose_sequence = first;  // older than one already answered: none
  c.Receive(server.Make(wire::Channel::Contact, 3, m, 14 * kMs), 14 * kMs);
  ASSERT_EQ(answered.size(), 1u);
  EXPECT_EQ(answered[0].first, second);
  EXPECT_EQ(answered[0].second, 1'500'000);
}

TEST(ConnectionTest, SilenceEndsTheSessionAfterDropAfterAndPingsGoOutWhenIdle) {
  ScriptedServer server;
  Connection c({}, {}, server.Sink());
  Handshake(&c, &server);
  for (int64_t t = 3 * kMs; t <= 10'002 * kMs; t += kMs) c.Poll(t);  // heard last at 2 ms
  EXPECT_GE(server.Count<protocol::Ping>(), 9);                      // one per idle second
  EXPECT_EQ(c.state(), ConnectionState::kClosed);
  EXPECT_EQ(c.close_reason(), CloseReason::kTimeout);
}

TEST(ConnectionTest, AServerPingIsAnsweredAndAGoodbyeCloses) {
  ScriptedServer server;
  Connection c({}, {}, server.Sink());
  Handshake(&c, &server);
  c.Receive(server.Make(wire::Channel::Control, 2, protocol::Ping{}, 5 * kMs), 5 * kMs);
  ASSERT_TRUE(std::holds_alternative<protocol::Pong>(server.received.back().message));
  EXPECT_EQ(std::get<protocol::Pong>(server.received.back().message).ping_sequence, 2u);
  c.Receive(server.Make(wire::Channel::Control, 2,
                        protocol::Goodbye{wire::GoodbyeReason::ServerShutdown}, 6 * kMs),
            6 * kMs);
  EXPECT_EQ(c.close_reason(), CloseReason::kServerGoodbye);
  EXPECT_EQ(c.server_goodbye(), wire::GoodbyeReason::ServerShutdown);
}

TEST(ConnectionTest, ForeignAndDamagedDatagramsAreCountedAndIgnored) {
  ScriptedServer server;
  Connection c({}, {}, server.Sink());
  Handshake(&c, &server);
  std::vector<uint8_t> other = server.Make(wire::Channel::Contact, 1, AModel(), 0);
  std::vector<uint8_t> damaged = other;
  damaged[9] ^= 0xFF;  // the file identifier
  c.Receive(damaged, 5 * kMs);
  const std::vector<uint8_t> noise(300, 0xAB);
  c.Receive(noise, 5 * kMs);
  EXPECT_EQ(c.counters().undecodable, 2u);
  EXPECT_FALSE(c.contact_model());
}

TEST(ConnectionTest, TheMeshIsAskedForAndMissingChunksAreRequested) {
  ScriptedServer server;
  ConnectionSettings s;
  s.fetch_mesh = true;
  SurfaceMesh got;
  ConnectionEvents events;
  events.on_mesh = [&](const SurfaceMesh& m) { got = m; };
  Connection c(s, events, server.Sink());
  Handshake(&c, &server);
  EXPECT_EQ(server.Count<protocol::MeshRequest>(), 2);
  // 100 rest positions in 2 chunks, 196 triangles in 3; chunk 1 of the triangles is lost.
  std::vector<float> positions(300);
  for (size_t i = 0; i < positions.size(); ++i) positions[i] = 0.001f * i;
  std::vector<uint32_t> triangles(3 * 196);
  for (size_t i = 0; i < triangles.size(); ++i) triangles[i] = i % 100;
  uint32_t sequence = 0;
  const auto send = [&](protocol::MeshChunk chunk, int64_t t) {
    chunk.object_id = 1;
    chunk.mesh_version = 1;
    c.Receive(server.Make(wire::Channel::Mesh, ++sequence, chunk, t, 4), t);
  };
  for (int i = 0; i < 2; ++i) {
    protocol::MeshChunk chunk;
    protocol::FillMeshChunk(wire::MeshPart::RestPositions, {.positions = positions}, i, &chunk);
    send(chunk, 4 * kMs);
  }
  for (int i : {0, 2}) {
    protocol::MeshChunk chunk;
    protocol::FillMeshChunk(wire::MeshPart::Triangles, {.indices = triangles}, i, &chunk);
    send(chunk, 4 * kMs);
  }
  EXPECT_FALSE(c.mesh());
  for (int64_t t = 4 * kMs; t <= 30 * kMs; t += kMs) c.Poll(t);
  ASSERT_EQ(server.Count<protocol::MissingChunks>(), 1);
  const protocol::MissingChunks* missing = nullptr;
  for (const protocol::Datagram& d : server.received)
    if (const auto* m = std::get_if<protocol::MissingChunks>(&d.message)) missing = m;
  EXPECT_EQ(missing->part, wire::MeshPart::Triangles);
  ASSERT_EQ(missing->chunk_indices.size(), 1u);
  EXPECT_EQ(missing->chunk_indices[0], 1);
  protocol::MeshChunk chunk;
  protocol::FillMeshChunk(wire::MeshPart::Triangles, {.indices = triangles}, 1, &chunk);
  send(chunk, 31 * kMs);
  ASSERT_TRUE(c.mesh());
  EXPECT_EQ(got.rest_positions_m, positions);
  EXPECT_EQ(got.triangles, triangles);
}

}  // namespace
}  // namespace hapfem::client
