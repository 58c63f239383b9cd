// Issue 9's floods (docs/RELIABILITY.md), against the real hapfemd on 127.0.0.1:
// - a handshake flood from 64 loopback source addresses (127.0.0.2 ...) while a real haptic
//   client connects: the client gets in within a second, the flood gets no session, and the
//   flood's sources never receive more bytes than they sent (amplification <= 1);
// - one haptic session flooding poses at 10x its rate from its own address next to a normal
//   one: the normal session loses no pose, the flooder is held to its source's quota.
// Every loop is bounded in count and time; the counts are printed.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "clients/client.h"
#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "paced_poses.h"
#include "udp_test_client.h"

namespace hapfem::reliability {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::Received;
using server::testing::UdpTestClient;

TEST(FloodTest, AHandshakeFloodFromManySourcesLeavesARealClientItsWayIn) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  constexpr int kSources = 64;
  constexpr int kRounds = 600;     // of one datagram per source: 38,400 datagrams
  constexpr int kRoundUs = 2'500;  // ~25,600 datagrams/s
  std::vector<std::unique_ptr<UdpTestClient>> flood;
  for (int i = 0; i < kSources; ++i)
    flood.push_back(std::make_unique<UdpTestClient>(daemon.udp_port(), 2 + i));
  const protocol::Hello hello = flood[0]->MakeHello(wire::Role::Haptic, {});
  protocol::Connect forged;  // a Connect with a cookie the server never gave
  std::mt19937 random(20261215);
  std::vector<uint8_t> cookie(protocol::kCookieBytes);
  for (uint8_t& b : cookie) b = static_cast<uint8_t>(random());
  forged.cookie.Assign(cookie);
  forged.hello = hello;

  std::atomic<bool> flooding{true};
  uint64_t sent = 0;
  std::thread flooder([&] {
    auto next = std::chrono::steady_clock::now();
    for (int round = 0; round < kRounds; ++round) {
      for (auto& source : flood) {
        // Mostly Hellos; every fourth round Connects with the forged cookie.
        if (round % 4 == 3) {
          source->Send(wire::Channel::Control, forged);
        } else {
          source->Send(wire::Channel::Control, hello);
        }
        ++sent;
        while (source->Receive(0)) {
        }
      }
      next += std::chrono::microseconds(kRoundUs);
      std::this_thread::sleep_until(next);
    }
    flooding = false;
  });

  // The real client, half a second into the flood.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  client::ClientSettings settings;
  settings.port = daemon.udp_port();
  settings.connection.role = wire::Role::Haptic;
  settings.connection.client_name = "real-haptic-client";
  client::Client real(settings);
  const auto start = std::chrono::steady_clock::now();
  const bool connected = real.Connect(1000);
  const double connect_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const bool flood_still_running = flooding.load();
  flooder.join();
  for (auto& source : flood) {
    while (source->Receive(20)) {
    }
  }

  uint64_t flood_bytes_sent = 0, flood_bytes_received = 0;
  for (auto& source : flood) {
    flood_bytes_sent += source->bytes_sent();
    flood_bytes_received += source->bytes_received();
  }
  const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  const auto value = [&](const std::string& name) { return client::MetricValue(m, name); };
  const double sessions_opened = value("hapfem_sessions_opened_total");
  const double unvalidated_in = value("hapfem_unvalidated_bytes_received_total");
  const double unvalidated_out = value("hapfem_unvalidated_bytes_sent_total");
  std::printf(
      "handshake flood: %" PRIu64
      " datagrams from %d sources (%.0f / s); the real client %s in "
      "%.1f ms%s; sessions opened %.0f; challenges %.0f, rejects %.0f, handshake-limited %.0f, "
      "rate-limited %.0f; the flood's bytes sent %" PRIu64 ", received %" PRIu64
      " (ratio %.3f); unvalidated bytes in %.0f, out %.0f (ratio %.3f)\n",
      sent, kSources, 1e6 / kRoundUs * kSources, connected ? "connected" : "did NOT connect",
      connect_ms, flood_still_running ? " (during the flood)" : "", sessions_opened,
      value("hapfem_challenges_total"), value("hapfem_rejects_total"),
      value("hapfem_datagrams_dropped_total{reason=\"handshake_limited\"}"),
      value("hapfem_datagrams_dropped_total{reason=\"rate_limited\"}"), flood_bytes_sent,
      flood_bytes_received,
      static_cast<double>(flood_bytes_received) / static_cast<double>(flood_bytes_sent),
      unvalidated_in, unvalidated_out, unvalidated_out / unvalidated_in);

  EXPECT_TRUE(connected);
  EXPECT_TRUE(flood_still_running);  // it connected while the flood went on
  EXPECT_LT(connect_ms, 1000.0);
  EXPECT_EQ(sessions_opened, 1.0);  // the real client's; the flood never returns a cookie
  EXPECT_LE(flood_bytes_received, flood_bytes_sent);
  EXPECT_LE(unvalidated_out, unvalidated_in);
  EXPECT_GT(value("hapfem_datagrams_dropped_total{reason=\"handshake_limited\"}"), 0.0);
}

TEST(FloodTest, AFloodingSessionIsHeldToItsQuotaAndTheNormalOneLosesNothing) {
  // A quota small enough to show: 2,000 datagrams/s per source (burst 500).
  DaemonProcess daemon(DaemonConfigText("[sessions]\nsession_packets_per_s = 2000.0\n"));
  ASSERT_TRUE(daemon.running());
  UdpTestClient normal(daemon.udp_port(), 1), flooder(daemon.udp_port(), 2);
  // Each haptic session takes the lowest free probe slot: the first to connect 0, the next 1.
  constexpr int kNormalProbe = 0, kFlooderProbe = 1;
  ASSERT_TRUE(normal.Handshake(normal.MakeHello(wire::Role::Haptic, {})));
  ASSERT_TRUE(flooder.Handshake(flooder.MakeHello(wire::Role::Haptic, {})));

  constexpr int kPoses = 2000;  // 2 s at 1 kHz; the flooder sends 10 per millisecond
  constexpr int kFloodPerMs = 10;
  std::atomic<bool> done{false};
  uint64_t flood_sent = 0;
  const auto flood_start = std::chrono::steady_clock::now();
  std::thread flood([&] {
    auto next = std::chrono::steady_clock::now();
    for (int i = 0; i < kPoses && !done; ++i) {
      for (int k = 0; k < kFloodPerMs; ++k, ++flood_sent)
        flooder.Send(wire::Channel::Probe, PoseAt(0.30f, 0.0f, 0.2f));
      while (flooder.Receive(0)) {
      }
      next += std::chrono::milliseconds(1);
      std::this_thread::sleep_until(next);
    }
  });
  PacedPoses poses(&normal);
  poses.Hold(kPoses, Press());
  done = true;
  flood.join();
  const double flood_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - flood_start).count();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));

  const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  const auto value = [&](const std::string& name) { return client::MetricValue(m, name); };
  const double normal_applied =
      value(client::ProbeMetric("hapfem_probe_poses_total", kNormalProbe));
  const double normal_lost =
      value(client::ProbeMetric("hapfem_probe_poses_lost_total", kNormalProbe));
  const double flood_applied =
      value(client::ProbeMetric("hapfem_probe_poses_total", kFlooderProbe));
  const double rate_limited = value("hapfem_datagrams_dropped_total{reason=\"rate_limited\"}");
  // The flooder's quota over the flood: rate x time + the burst, plus its handshake's share.
  const double quota = 2000.0 * flood_s + 500.0;
  std::printf(
      "rate flood: the normal session sent %d poses, %.0f applied, %.0f lost, %zu models back; "
      "the flooder sent %" PRIu64
      " in %.2f s (%.0f / s), %.0f applied (quota %.0f), %.0f "
      "rate-limited\n",
      kPoses, normal_applied, normal_lost, poses.models().size(), flood_sent, flood_s,
      flood_sent / flood_s, flood_applied, quota, rate_limited);

  EXPECT_EQ(normal_applied, kPoses);  // loopback: none lost, none refused
  EXPECT_EQ(normal_lost, 0.0);
  EXPECT_LE(flood_applied, quota);
  EXPECT_GE(flood_applied, 0.8 * 2000.0 * flood_s);  // held to the quota, not below it
  EXPECT_EQ(rate_limited + flood_applied, static_cast<double>(flood_sent));
}

}  // namespace
}  // namespace hapfem::reliability
