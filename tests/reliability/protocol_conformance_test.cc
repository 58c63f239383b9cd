// Issue 19's "the protocol as written" (docs/PROTOCOL.md sections 4 and 5), against the real
// hapfemd on 127.0.0.1: what a client written from the spec alone met.
// - A refused reliable Control message (a Subscribe with a negative rate) is acknowledged and
//   answered by an Error; the Control stream goes on (it used to wedge the session).
// - Errors answer the other refused in-session datagrams (a MeshRequest for no object, a
//   viewer's ProbePose), at most one per code per 2 s.
// - A stream at any requested rate stays within the caps (a rate of 1e-10 Hz used to overflow
//   the period and send the stream every tick).
// Every wait is bounded.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "paced_poses.h"
#include "udp_test_client.h"

namespace hapfem::reliability {
namespace {

using server::testing::As;
using server::testing::Command;
using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::Is;
using server::testing::Received;
using server::testing::UdpTestClient;

// The next Error within timeout_ms, if any.
std::optional<protocol::Error> NextError(UdpTestClient* client, int timeout_ms = 2000) {
  const std::optional<Received> r =
      client->ReceiveUntil([](const Received& d) { return Is<protocol::Error>(d); }, timeout_ms);
  if (!r) return std::nullopt;
  return As<protocol::Error>(*r);
}

TEST(ProtocolConformanceTest, ARefusedReliableControlMessageIsAnsweredAndTheStreamGoesOn) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient viewer(daemon.udp_port());
  ASSERT_TRUE(viewer.Handshake(viewer.MakeHello(wire::Role::Viewer, {})));

  protocol::Subscribe bad;
  bad.streams.PushBack(wire::StreamRate(wire::Stream::Stats, -1.0f));  // the decoder refuses it
  viewer.Send(wire::Channel::Control, bad);
  const uint32_t bad_sequence = viewer.control_sequence();
  const std::optional<protocol::Error> refused = NextError(&viewer);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->code, wire::ErrorCode::BadValue);
  EXPECT_EQ(refused->offending_channel, wire::Channel::Control);
  EXPECT_EQ(refused->offending_sequence, bad_sequence);
  EXPECT_NE(refused->detail.view().find("subscribe.streams"), std::string_view::npos)
      << refused->detail.view();

  // The stream goes on: the next reliable message is processed and answered.
  const auto pause = Command(&viewer, wire::CommandKind::Pause, "", 7);
  ASSERT_TRUE(pause) << "the Control stream is wedged behind the refused Subscribe";
  EXPECT_EQ(pause->error, wire::ErrorCode::NotAllowed);  // a viewer's, by default

  // A MeshRequest for an object the server does not have: another code's Error.
  protocol::MeshRequest no_object;
  no_object.object_id = 999;
  viewer.Send(wire::Channel::Control, no_object);
  // (BadValue was used 2 s ago at most: one per code per 2 s.)
  std::this_thread::sleep_for(std::chrono::milliseconds(2100));
  viewer.Send(wire::Channel::Control, no_object);
  const std::optional<protocol::Error> unknown = NextError(&viewer);
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->code, wire::ErrorCode::BadValue);
  EXPECT_NE(unknown->detail.view().find("no object 999"), std::string_view::npos);

  // A viewer's ProbePose: NotAllowed.
  viewer.Send(wire::Channel::Probe, Press());
  const std::optional<protocol::Error> not_allowed = NextError(&viewer);
  ASSERT_TRUE(not_allowed);
  EXPECT_EQ(not_allowed->code, wire::ErrorCode::NotAllowed);
  EXPECT_EQ(not_allowed->offending_channel, wire::Channel::Probe);

  const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  std::printf("errors: %.0f sent, %.0f withheld by the budget\n",
              client::MetricValue(m, "hapfem_errors_sent_total"),
              client::MetricValue(m, "hapfem_errors_withheld_total"));
  EXPECT_EQ(client::MetricValue(m, "hapfem_errors_sent_total"), 3.0);
  EXPECT_EQ(client::MetricValue(m, "hapfem_errors_withheld_total"), 1.0);
}

// Frames seen by a viewer subscribed to VertexFrames at rate_hz, over window_ms.
size_t FramesAt(uint16_t port, float rate_hz, int window_ms) {
  UdpTestClient viewer(port);
  EXPECT_TRUE(viewer.Handshake(viewer.MakeHello(
      wire::Role::Viewer, {wire::StreamRate(wire::Stream::VertexFrames, rate_hz)})));
  std::set<uint32_t> frames;
  const int64_t end = server::testing::SteadyNowNs() + window_ms * 1'000'000LL;
  while (server::testing::SteadyNowNs() < end) {
    if (const std::optional<Received> r = viewer.Receive(10)) {
      if (const auto* f = std::get_if<protocol::VertexFrameChunk>(&r->datagram.message))
        frames.insert(f->frame_id);
    }
  }
  return frames.size();
}

TEST(ProtocolConformanceTest, AStreamAtAnyRateStaysInsideTheCaps) {
  DaemonProcess daemon(DaemonConfigText("[frames]\nmax_rate_hz = 50.0\n"));
  ASSERT_TRUE(daemon.running());
  const size_t slow = FramesAt(daemon.udp_port(), 1e-10f, 1000);
  const size_t fast = FramesAt(daemon.udp_port(), 1e9f, 1000);
  std::printf("frames in 1 s: at 1e-10 Hz asked %zu, at 1e9 Hz asked %zu (cap 50 Hz)\n", slow,
              fast);
  EXPECT_LE(slow, 1u);   // the first at once, the next after 100 s (the slowest rate)
  EXPECT_LE(fast, 52u);  // the cap, and one more for where the second starts
  EXPECT_GE(fast, 25u);  // it is sent: half the cap on this VM at worst
}

}  // namespace
}  // namespace hapfem::reliability
