// Issue 19's cheap denials of service (docs/RELIABILITY.md "Budgets"), against the real hapfemd
// on 127.0.0.1:
// - keyless 1-byte junk at 20,000 datagrams/s from the haptic client's own address (another
//   port) beside its session: the session's datagrams are charged to the session once they
//   authenticate, the junk to its source's budget, so the session loses (almost) no pose — in
//   the plain and the sealed mode;
// - a Hello flood from one socket on 127.0.0.1 (20/s and 250/s) beside a new client on
//   127.0.0.1: the handshake budget is kept per address and port, so the client connects.
// Every loop is bounded in count and time; the counts are printed.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "clients/client.h"
#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "paced_poses.h"
#include "test_key.h"
#include "udp_test_client.h"

namespace hapfem::reliability {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::UdpTestClient;

// Sends 1-byte datagrams to 127.0.0.1:port from a socket of its own at per_ms a millisecond
// until `stop`; @returns how many.
uint64_t Junk(uint16_t port, int per_ms, const std::atomic<bool>& stop) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(port);
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const uint8_t byte = 0x42;
  uint64_t sent = 0;
  auto next = std::chrono::steady_clock::now();
  for (int ms = 0; ms < 20'000 && !stop; ++ms) {  // at most 20 s
    for (int i = 0; i < per_ms; ++i, ++sent)
      sendto(fd, &byte, 1, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  close(fd);
  return sent;
}

class KeylessJunkTest : public ::testing::TestWithParam<bool> {};

TEST_P(KeylessJunkTest, FromTheClientsOwnAddressCostsItNoPoses) {
  const bool sealed = GetParam();
  const TestKeyFile key;
  DaemonProcess daemon(DaemonConfigText(sealed ? key.ConfigSection() : ""));
  ASSERT_TRUE(daemon.running());
  client::ClientSettings settings;
  settings.port = daemon.udp_port();
  settings.connection.client_name = "haptic beside junk";
  if (sealed) settings.connection.key = key.key();
  client::Client haptic(settings);
  ASSERT_TRUE(haptic.Connect(3000));

  std::atomic<bool> stop{false};
  uint64_t junk_sent = 0;
  const auto junk_start = std::chrono::steady_clock::now();
  std::thread junk([&] { junk_sent = Junk(daemon.udp_port(), 20, stop); });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the junk is flowing
  const uint64_t sent_before = haptic.status().counters.poses_sent;
  constexpr int kPoses = 2000;
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < kPoses; ++i) {
    haptic.SendPose(i < 200 ? Away() : Press());
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  stop = true;
  junk.join();
  const double junk_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - junk_start).count();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const uint64_t poses_sent = haptic.status().counters.poses_sent - sent_before;

  const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  const auto value = [&](const std::string& name) { return client::MetricValue(m, name); };
  const double applied = value(client::ProbeMetric("hapfem_probe_poses_total", 0));
  const double lost = value(client::ProbeMetric("hapfem_probe_poses_lost_total", 0));
  const double rate_limited = value("hapfem_datagrams_dropped_total{reason=\"rate_limited\"}");
  std::printf(
      "%s mode: %llu junk datagrams in %.2f s (%.0f / s) from 127.0.0.1 beside the session: "
      "%llu poses sent, %.0f applied, %.0f lost (%.2f %%); %.0f datagrams rate-limited\n",
      sealed ? "sealed" : "plain", static_cast<unsigned long long>(junk_sent), junk_s,
      junk_sent / junk_s, static_cast<unsigned long long>(poses_sent), applied, lost,
      100.0 * lost / std::max<double>(1.0, static_cast<double>(poses_sent)), rate_limited);
  EXPECT_GT(junk_sent / junk_s, 15'000.0);  // the flood was there
  EXPECT_GT(rate_limited, 0.0);             // and held to its budget
  EXPECT_LE(lost, 0.01 * poses_sent);
  EXPECT_GE(applied, 0.99 * poses_sent);
}

INSTANTIATE_TEST_SUITE_P(Modes, KeylessJunkTest, ::testing::Values(false, true),
                         [](const auto& mode) { return mode.param ? "sealed" : "plain"; });

class HelloFloodTest : public ::testing::TestWithParam<int> {};

TEST_P(HelloFloodTest, FromTheSameAddressLeavesANewClientItsWayIn) {
  const int hellos_per_s = GetParam();
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient flood(daemon.udp_port());  // 127.0.0.1, as the client
  const protocol::Hello hello = flood.MakeHello(wire::Role::Haptic, {});
  std::atomic<bool> stop{false};
  std::thread flooder([&] {
    auto next = std::chrono::steady_clock::now();
    const auto period = std::chrono::microseconds(1'000'000 / hellos_per_s);
    for (int i = 0; i < 10 * hellos_per_s && !stop; ++i) {  // at most 10 s
      flood.Send(wire::Channel::Control, hello, true);
      while (flood.Receive(0)) {
      }
      next += period;
      std::this_thread::sleep_until(next);
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // its budget long drained
  client::ClientSettings settings;
  settings.port = daemon.udp_port();
  settings.connection.role = wire::Role::Viewer;
  client::Client newcomer(settings);
  const auto start = std::chrono::steady_clock::now();
  const bool connected = newcomer.Connect(1000);
  const double connect_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  stop = true;
  flooder.join();
  const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  std::printf(
      "%d Hellos/s from 127.0.0.1: a new client on 127.0.0.1 %s in %.1f ms; %.0f Hellos "
      "handshake-limited\n",
      hellos_per_s, connected ? "connected" : "did NOT connect", connect_ms,
      client::MetricValue(m, "hapfem_datagrams_dropped_total{reason=\"handshake_limited\"}"));
  EXPECT_TRUE(connected);
  EXPECT_LT(connect_ms, 1000.0);
  EXPECT_GT(client::MetricValue(m, "hapfem_datagrams_dropped_total{reason=\"handshake_limited\"}"),
            0.0);
}

INSTANTIATE_TEST_SUITE_P(Rates, HelloFloodTest, ::testing::Values(20, 250));

// Sessions squatted from one address: it gets sessions.max_sessions_per_address of them, and a
// client from another address still gets in.
TEST(SquattingTest, SessionsFromOneAddressLeaveOthersAWayIn) {
  DaemonProcess daemon(DaemonConfigText(""));  // 16 sessions, 8 per address
  ASSERT_TRUE(daemon.running());
  std::vector<std::unique_ptr<UdpTestClient>> squatters;
  int welcomed = 0, full = 0;
  for (int i = 0; i < 16; ++i) {
    squatters.push_back(std::make_unique<UdpTestClient>(daemon.udp_port(), 1));
    const std::optional<server::testing::Received> reply =
        squatters.back()->Handshake(squatters.back()->MakeHello(wire::Role::Observer, {}));
    ASSERT_TRUE(reply) << i;
    if (server::testing::Is<protocol::Welcome>(*reply)) ++welcomed;
    if (const auto* r = std::get_if<protocol::Reject>(&reply->datagram.message))
      full += r->reason == wire::RejectReason::ServerFull;
  }
  UdpTestClient other(daemon.udp_port(), 2);  // 127.0.0.2
  const bool other_in =
      server::testing::Welcomed(other.Handshake(other.MakeHello(wire::Role::Viewer, {})));
  std::printf(
      "16 sessions asked from 127.0.0.1: %d opened, %d ServerFull; a client from "
      "127.0.0.2 %s\n",
      welcomed, full, other_in ? "connected" : "did NOT connect");
  EXPECT_EQ(welcomed, 8);
  EXPECT_EQ(full, 8);
  EXPECT_TRUE(other_in);
}

// Haptic sessions that never send a pose give their probes up after sessions.probe_idle_ms.
TEST(SquattingTest, PoselessHapticSessionsReleaseTheirProbes) {
  DaemonProcess daemon(DaemonConfigText("[sessions]\nprobe_idle_ms = 500\n"));
  ASSERT_TRUE(daemon.running());
  std::vector<std::unique_ptr<UdpTestClient>> idle;
  for (int i = 0; i < 4; ++i) {
    idle.push_back(std::make_unique<UdpTestClient>(daemon.udp_port()));
    ASSERT_TRUE(server::testing::Welcomed(
        idle.back()->Handshake(idle.back()->MakeHello(wire::Role::Haptic, {}))));
  }
  UdpTestClient late(daemon.udp_port());
  const std::optional<server::testing::Received> refused =
      late.Handshake(late.MakeHello(wire::Role::Haptic, {}));
  ASSERT_TRUE(refused);
  EXPECT_TRUE(server::testing::Is<protocol::Reject>(*refused));  // every probe held
  const auto start = std::chrono::steady_clock::now();
  int goodbyes = 0;
  for (auto& c : idle) {
    const std::optional<server::testing::Received> bye = c->ReceiveUntil(
        [](const server::testing::Received& r) {
          return server::testing::Is<protocol::Goodbye>(r);
        },
        2000);
    goodbyes +=
        bye && server::testing::As<protocol::Goodbye>(*bye).reason == wire::GoodbyeReason::Timeout;
  }
  const double released_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  UdpTestClient next(daemon.udp_port());
  const bool next_in =
      server::testing::Welcomed(next.Handshake(next.MakeHello(wire::Role::Haptic, {})));
  const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  std::printf(
      "4 pose-less haptic sessions (probe_idle_ms 500): %d Goodbye(Timeout) within "
      "%.0f ms of the check; a new haptic client %s; %.0f counted\n",
      goodbyes, released_ms, next_in ? "got a probe" : "did NOT get a probe",
      client::MetricValue(m, "hapfem_sessions_probe_idle_total"));
  EXPECT_EQ(goodbyes, 4);
  EXPECT_LT(released_ms, 1500.0);  // 500 ms and the housekeeping's period, on a late VM
  EXPECT_TRUE(next_in);
  EXPECT_EQ(client::MetricValue(m, "hapfem_sessions_probe_idle_total"), 4.0);
}

// A MeshRequest every millisecond: one transfer of a part at a time, and the mesh chunks held
// to the session's byte budget (sessions.session_bytes_per_s; here 200 kB/s, a burst of 50 kB).
TEST(ByteBudgetTest, AMeshRequestEveryMillisecondStaysInsideTheSessionsBudget) {
  DaemonProcess daemon(DaemonConfigText("[sessions]\nsession_bytes_per_s = 200000.0\n"));
  ASSERT_TRUE(daemon.running());
  UdpTestClient viewer(daemon.udp_port());
  const std::optional<server::testing::Received> welcome =
      viewer.Handshake(viewer.MakeHello(wire::Role::Viewer, {}));
  ASSERT_TRUE(server::testing::Welcomed(welcome));
  const uint32_t object = server::testing::As<protocol::Welcome>(*welcome).object.object_id;
  constexpr int kRequests = 2000;
  uint64_t mesh_bytes = 0, mesh_chunks = 0, requests_bytes = 0;
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  for (int i = 0; i < kRequests; ++i) {
    protocol::MeshRequest r;
    r.object_id = object;
    r.part = i % 2 ? wire::MeshPart::Triangles : wire::MeshPart::RestPositions;
    requests_bytes += viewer.Send(wire::Channel::Control, r);
    while (const std::optional<server::testing::Received> d = viewer.Receive(0)) {
      if (server::testing::Is<protocol::MeshChunk>(*d)) {
        mesh_bytes += d->size;
        ++mesh_chunks;
      }
    }
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "a MeshRequest every ms for %.2f s: %llu mesh chunks, %llu bytes (%.0f B/s; budget "
      "200000 B/s + a 50000 B burst) for %llu bytes of requests\n",
      seconds, static_cast<unsigned long long>(mesh_chunks),
      static_cast<unsigned long long>(mesh_bytes), mesh_bytes / seconds,
      static_cast<unsigned long long>(requests_bytes));
  EXPECT_GT(mesh_chunks, 0u);
  // The budget over the run, its burst, and the one datagram it may overdraw by.
  EXPECT_LE(mesh_bytes, 200000.0 * seconds + 50000.0 + 1500.0);
}

}  // namespace
}  // namespace hapfem::reliability
