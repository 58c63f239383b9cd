// Issue 19's "the protocol as written" (docs/PROTOCOL.md sections 4 and 5), against the real
// hapfemd on 127.0.0.1: what a client written from the spec alone met.
// - A refused reliable Control message (a Subscribe with a negative rate) is acknowledged and
//   answered by an Error; the Control stream goes on (it used to wedge the session).
// - Errors answer the other refused in-session datagrams (a MeshRequest for no object, a
//   viewer's ProbePose), at most one per code per 2 s.
// - A stream at any requested rate stays within the caps (a rate of 1e-10 Hz used to overflow
//   the period and send the stream every tick), for one viewer and for 15 at once.
// Every wait is bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <set>
#include <thread>
#include <vector>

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

// 15 viewers at once, each asking VertexFrames at another rate — from below the slowest to
// beyond what a float holds, and the rates that are not rates: each gets at most its granted
// rate (frames.max_rate_hz at most), so the bytes out stay what the caps allow (15 such viewers
// used to pull 42 MB/s).
TEST(ProtocolConformanceTest, FifteenViewersAtAnyRateStayInsideTheCaps) {
  DaemonProcess daemon(DaemonConfigText(""));  // frames.max_rate_hz 120, 8 sessions per address
  ASSERT_TRUE(daemon.running());
  constexpr double kCapHz = 120.0;
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float> rates = {1e-10f,
                                    1e-3f,
                                    0.01f,
                                    0.5f,
                                    1.0f,
                                    30.0f,
                                    60.0f,
                                    120.0f,
                                    121.0f,
                                    1e3f,
                                    1e6f,
                                    1e9f,
                                    std::numeric_limits<float>::max(),
                                    inf,
                                    std::numeric_limits<float>::quiet_NaN()};
  std::vector<std::unique_ptr<UdpTestClient>> viewers;
  for (size_t i = 0; i < rates.size(); ++i) {
    viewers.push_back(std::make_unique<UdpTestClient>(daemon.udp_port(), 1 + i % 2));
    UdpTestClient& v = *viewers.back();
    // A Hello with a rate that is no number is no Hello (the decoder's gate: no answer); such
    // rates come in a Subscribe, which is answered by an Error and changes no grant.
    const wire::StreamRate rate(wire::Stream::VertexFrames, rates[i]);
    const bool finite = std::isfinite(rates[i]);
    ASSERT_TRUE(server::testing::Welcomed(v.Handshake(v.MakeHello(
        wire::Role::Viewer, finite ? std::vector{rate} : std::vector<wire::StreamRate>{}))))
        << "viewer " << i;
    if (!finite) {
      protocol::Subscribe subscribe;
      subscribe.streams.PushBack(rate);
      v.Send(wire::Channel::Control, subscribe);
    }
  }
  std::vector<std::set<uint32_t>> frames(rates.size());
  std::vector<uint64_t> bytes(rates.size(), 0);
  size_t largest_chunk = 0;
  const int64_t start = server::testing::SteadyNowNs();
  const int64_t end = start + 3'000'000'000LL;
  while (server::testing::SteadyNowNs() < end) {
    for (size_t i = 0; i < viewers.size(); ++i) {
      while (const std::optional<Received> r = viewers[i]->Receive(0)) {
        if (const auto* f = std::get_if<protocol::VertexFrameChunk>(&r->datagram.message)) {
          frames[i].insert(f->frame_id);
          bytes[i] += r->size;
          largest_chunk = std::max(largest_chunk, r->size);
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double seconds = (server::testing::SteadyNowNs() - start) * 1e-9;
  uint64_t total = 0;
  double allowed = 0;  // bytes: each viewer's granted rate over the run, one more frame
  for (size_t i = 0; i < rates.size(); ++i) {
    total += bytes[i];
    const bool sent = std::isfinite(rates[i]) && rates[i] > 0;
    const double granted_hz =
        sent ? std::min(std::max<double>(rates[i], wire::kSlowestStreamHz), kCapHz) : 0;
    const double frame_bytes = frames[i].empty() ? 0.0 : double(bytes[i]) / frames[i].size();
    std::printf("  asked %-12g Hz: granted %7.2f Hz, %3zu frames (%.1f/s), %7.0f B/s\n",
                double(rates[i]), granted_hz, frames[i].size(), frames[i].size() / seconds,
                bytes[i] / seconds);
    EXPECT_LE(double(frames[i].size()), granted_hz * seconds + 2) << "asked " << rates[i];
    if (!sent) {
      EXPECT_EQ(frames[i].size(), 0u) << "asked " << rates[i];
    }
    allowed += (granted_hz * seconds + 2) * frame_bytes;
  }
  const double cap_bytes_per_s =
      15 * kCapHz * double(bytes[7]) / std::max<size_t>(1, frames[7].size());
  std::printf(
      "15 viewers at any rate for %.2f s: %.0f B/s out in frames (15 viewers at the %g Hz cap: "
      "%.0f B/s); largest chunk %zu B\n",
      seconds, total / seconds, kCapHz, cap_bytes_per_s, largest_chunk);
  EXPECT_LE(double(total), allowed + 1.0);
  EXPECT_LE(total / seconds, cap_bytes_per_s * 1.05);
  EXPECT_GE(frames[7].size(), 120u);  // the 120 Hz viewer is served: a third of it on this VM
}

}  // namespace
}  // namespace hapfem::reliability
