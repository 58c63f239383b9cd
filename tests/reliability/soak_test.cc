// Issue 9's soak (docs/RELIABILITY.md): the real hapfemd for HAPFEM_SOAK_SECONDS (two minutes
// under the sanitizers, where it finds what it is for; 20 s in the release build) behind the
// fault proxy (loss, duplication, reordering, truncation both ways), with one haptic session
// that stays and churn around it: haptic clients that press for a while and then say goodbye,
// device clients (hapfem-device processes) killed mid-stream (their sessions time out), and
// viewers that come and go. At the end: the daemon
// is alive and stops cleanly (under ASan any report would have aborted it), its resident
// memory and open descriptors are flat over the second half, and the ledger closes — every
// datagram the proxy delivered to the server was received, and each was applied or counted in
// exactly one drop reason. Seeded; 127.0.0.1 only; bounded.
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "clients/client.h"
#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "fault_proxy.h"
#include "paced_poses.h"
#include "short_sessions.h"
#include "spawned_device.h"

namespace hapfem::reliability {
namespace {

using client::Client;
using client::ClientSettings;
using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;

constexpr uint32_t kSeed = 20261215;

long ResidentKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

int OpenDescriptors(pid_t pid) {
  int n = 0;
  std::error_code error;
  for (auto it = std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", error);
       !error && it != std::filesystem::directory_iterator(); it.increment(error))
    ++n;
  return n;
}

ClientSettings Settings(uint16_t port, wire::Role role, const std::string& name) {
  ClientSettings s;
  s.port = port;
  s.connection.role = role;
  s.connection.client_name = name;
  if (role == wire::Role::Viewer) {
    s.connection.fetch_mesh = true;
    s.connection.streams = {wire::StreamRate(wire::Stream::VertexFrames, 60.0f)};
  }
  return s;
}

TEST(SoakTest, ChurnAndFaultsLeaveMemoryDescriptorsAndTheLedgerFlat) {
  DaemonProcess daemon(DaemonConfigText(kShortSessions));
  ASSERT_TRUE(daemon.running());
  Impairment faults;
  faults.loss = 0.05;
  faults.duplicate = 0.05;
  faults.reorder = 0.02;
  faults.truncate = 0.01;
  FaultProxy proxy(daemon.udp_port(), faults, faults, kSeed);
  std::mt19937 random(kSeed);

  Client steady(Settings(proxy.port(), wire::Role::Haptic, "soak steady"));
  ASSERT_TRUE(steady.Connect(5000));
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::seconds(HAPFEM_SOAK_SECONDS);
  const auto half = start + std::chrono::seconds(HAPFEM_SOAK_SECONDS) / 2;
  long rss_half_kb = -1;
  int fds_half = -1;
  int churned = 0, killed = 0, viewers = 0, connect_failures = 0;
  std::unique_ptr<Client> churn, viewer;
  std::unique_ptr<SpawnedDevice> device;
  auto churn_until = start, viewer_until = start;
  const protocol::ProbePose press = Press(), away = Away();
  int64_t tick = 0;
  while (std::chrono::steady_clock::now() < end) {
    const auto now = std::chrono::steady_clock::now();
    if (rss_half_kb < 0 && now >= half) {
      rss_half_kb = ResidentKb(daemon.pid());
      fds_half = OpenDescriptors(daemon.pid());
    }
    // The steady client presses and lifts every 2 s; the churning one likewise, offset.
    steady.SendPose((tick / 1000) % 2 ? press : away);
    if (churn) churn->SendPose((tick / 700) % 2 ? away : press);
    if (now >= churn_until) {
      // In turn: a client that says goodbye (Close), and a device process killed.
      churn.reset();
      if (device) {
        device->Kill();
        ++killed;
      }
      device.reset();
      if (churned % 2 == 0) {
        churn = std::make_unique<Client>(Settings(proxy.port(), wire::Role::Haptic, "soak churn"));
        connect_failures += !churn->Connect(3000);
      } else {
        device = std::make_unique<SpawnedDevice>(
            proxy.port(), std::vector<std::string>{"--duration", "60", "--no-reconnect"});
        connect_failures += !device->running();
      }
      ++churned;
      churn_until = now + std::chrono::milliseconds(500 + random() % 1000);
    }
    if (now >= viewer_until) {
      viewer = std::make_unique<Client>(Settings(proxy.port(), wire::Role::Viewer, "soak view"));
      connect_failures += !viewer->Connect(3000);
      ++viewers;
      viewer_until = now + std::chrono::milliseconds(1000 + random() % 2000);
    }
    // Drain the daemon's log: a full stderr pipe would block its network thread's logging.
    if (tick % 100 == 0) daemon.ReadLog();
    ++tick;
    std::this_thread::sleep_until(start + std::chrono::milliseconds(tick));
  }
  daemon.ReadLog();
  device.reset();
  churn.reset();
  viewer.reset();
  steady.Close();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // abandoned sessions time out
  daemon.ReadLog();
  const long rss_end_kb = ResidentKb(daemon.pid());
  const int fds_end = OpenDescriptors(daemon.pid());
  const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  const auto value = [&](const std::string& name) { return client::MetricValue(m, name); };
  const double received = value("hapfem_datagrams_received_total");
  const double applied = value("hapfem_datagrams_applied_total");
  double dropped = 0;
  for (size_t at = m.find("hapfem_datagrams_dropped_total{"); at != std::string::npos;
       at = m.find("hapfem_datagrams_dropped_total{", at + 1)) {
    dropped += std::stod(m.substr(m.find('}', at) + 1));
  }
  const ProxyCounts up = proxy.to_server(), down = proxy.to_client();
  daemon.Signal(SIGTERM);
  const int exit_status = daemon.WaitForExit(5000);

  std::printf(
      "soak [seed %u] %d s: %d churning haptic sessions (%d killed), %d viewers, %d connects "
      "failed; daemon RSS %ld kB at half time, %ld kB at the end (%+ld kB); descriptors %d, %d; "
      "proxy to the server: %llu in, %llu delivered (%llu duplicated, %llu truncated); the "
      "server received %.0f = applied %.0f + dropped %.0f; sessions opened %.0f, timed out "
      "%.0f; exit status %d\n",
      kSeed, HAPFEM_SOAK_SECONDS, churned, killed, viewers, connect_failures, rss_half_kb,
      rss_end_kb, rss_end_kb - rss_half_kb, fds_half, fds_end,
      static_cast<unsigned long long>(up.in), static_cast<unsigned long long>(up.delivered),
      static_cast<unsigned long long>(up.duplicated), static_cast<unsigned long long>(up.truncated),
      received, applied, dropped, value("hapfem_sessions_opened_total"),
      value("hapfem_sessions_timed_out_total"), exit_status);

  EXPECT_EQ(exit_status, 0);  // alive to the end, and a clean stop
  EXPECT_EQ(received, static_cast<double>(up.delivered));
  EXPECT_EQ(received, applied + dropped);
  EXPECT_TRUE(up.balanced() && down.balanced());
  EXPECT_EQ(fds_end, fds_half);
  // Flat: the second half adds at most 4 MB (ASan keeps freed memory in quarantine for a
  // while, which shows as a little growth).
  EXPECT_LE(rss_end_kb - rss_half_kb, 4096);
  EXPECT_GT(value("hapfem_sessions_timed_out_total"), 0.0);
  EXPECT_EQ(connect_failures, 0);
}

}  // namespace
}  // namespace hapfem::reliability
