// Issue 9's fault matrix: a haptic client (the device bridge with the simulated Touch) and a
// viewer run through the fault proxy against the real hapfemd, one cell per impairment.
// Per cell it prints (docs/RELIABILITY.md): contact models sent/delivered, poses applied out of
// order and duplicates applied (both must be 0), frames complete of those sent, whether the
// session survived, the time to recover, the largest force and force change at the device,
// and the proxy's ledger. Seeded; 127.0.0.1 only; every loop bounded.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "clients/client.h"
#include "clients/device_bridge.h"
#include "clients/probe_motion.h"
#include "clients/server_metrics.h"
#include "clients/simulated_device.h"
#include "daemon_process.h"
#include "fault_proxy.h"
#include "short_sessions.h"
#include "test_key.h"

namespace hapfem::reliability {
namespace {

using client::Client;
using client::ClientSettings;
using client::ConnectionState;
using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;

constexpr uint32_t kSeed = 20261215;
constexpr double kRunS = 3.0;
constexpr int kBlackoutAtMs = 1000;

struct Cell {
  const char* name;
  Impairment impairment;  // both directions
  int blackout_ms = 0;
  bool survives = true;  // a blackout longer than drop_after_ms ends the session
  // Corruption: the plain protocol has no integrity check of its own (on a real network UDP's
  // checksum drops most corrupted datagrams; the proxy re-sends them with a good one), so a
  // corrupted datagram that still decodes is taken as it is — a sequence or a pose with
  // flipped bits. Such cells assert what holds regardless: the session survives, the forces
  // stay inside the clamps, every datagram is accounted. The sealed mode drops them: its
  // cells assert everything.
  bool corrupted = false;
  bool sealed = false;  // the daemon and both clients with a pre-shared key
};

Impairment Make(double loss, double reorder, double duplicate, double corrupt) {
  Impairment m;
  m.loss = loss;
  m.reorder = reorder;
  m.duplicate = duplicate;
  m.corrupt = corrupt;
  return m;
}

std::vector<Cell> Cells() {
  Impairment burst;
  burst.burst_enter = 0.01;
  burst.burst_leave = 0.2;  // bursts of 5 datagrams on average, ~5 % lost
  Impairment jitter;
  jitter.delay_ms = 2;
  jitter.jitter_ms = 2;
  Impairment truncated;
  truncated.truncate = 0.05;
  return {
      {"clean", {}},
      {"5% loss", Make(0.05, 0, 0, 0)},
      {"burst loss", burst},
      {"delay 2 +- 2 ms", jitter},
      {"5% truncated", truncated},
      {"20% loss, 10% reorder, 10% dup", Make(0.20, 0.10, 0.10, 0)},
      {"2% corrupt (plain mode)", Make(0, 0, 0, 0.02), 0, true, true},
      {"2% corrupt (sealed mode)", Make(0, 0, 0, 0.02), 0, true, false, true},
      {"20% loss, 10% reorder, 10% dup (sealed)", Make(0.20, 0.10, 0.10, 0), 0, true, false, true},
      {"300 ms blackout", {}, 300},
      {"1500 ms blackout (> 1 s timeout)", {}, 1500, false},
  };
}

ClientSettings Via(const FaultProxy& proxy, hapfem::wire::Role role,
                   const std::optional<hapfem::protocol::Key>& key) {
  ClientSettings s;
  s.port = proxy.port();
  s.connection.key = key;
  s.connection.role = role;
  s.connection.client_name = std::string("fault-matrix-") + hapfem::wire::EnumNameRole(role);
  if (role == hapfem::wire::Role::Viewer) {
    s.connection.fetch_mesh = true;
    s.connection.streams = {hapfem::wire::StreamRate(hapfem::wire::Stream::VertexFrames, 60.0f)};
  }
  return s;
}

class FaultMatrixTest : public ::testing::TestWithParam<Cell> {};

TEST_P(FaultMatrixTest, NothingOutOfOrderOrTwiceForcesInsideTheClampsSessionAsExpected) {
  const Cell& cell = GetParam();
  const TestKeyFile key_file;
  const std::optional<hapfem::protocol::Key> key =
      cell.sealed ? std::optional(key_file.key()) : std::nullopt;
  DaemonProcess daemon(
      DaemonConfigText(kShortSessions + (cell.sealed ? key_file.ConfigSection() : "")));
  ASSERT_TRUE(daemon.running());
  FaultProxy proxy(daemon.udp_port(), cell.impairment, cell.impairment, kSeed);

  // The haptic side: models' pose sequences must never go back; arrival times for recovery.
  std::mutex mutex;
  uint32_t newest_pose = 0, pose_went_back = 0;
  std::vector<int64_t> arrivals;
  arrivals.reserve(10000);
  ClientSettings hs = Via(proxy, hapfem::wire::Role::Haptic, key);
  hs.events.on_contact_model = [&](const client::ContactSample& m) {
    std::lock_guard lock(mutex);
    if (m.model.pose_sequence < newest_pose) ++pose_went_back;
    newest_pose = std::max(newest_pose, m.model.pose_sequence);
    if (arrivals.size() < arrivals.capacity()) arrivals.push_back(m.received_ns);
  };
  auto haptic = std::make_unique<Client>(hs);
  Client viewer(Via(proxy, hapfem::wire::Role::Viewer, key));
  ASSERT_TRUE(haptic->Connect(8000)) << client::ToString(haptic->status().close_reason);
  ASSERT_TRUE(viewer.Connect(8000)) << client::ToString(viewer.status().close_reason);

  client::MotionSettings hand;  // a poke 2 cm into the test beam's top, once per run
  hand.centre_m = {0.35, 0.0, 0.08};
  hand.depth_m = 0.03;
  hand.period_s = kRunS;
  client::ProbeMotion script(hand);
  client::SimulatedDevice device({}, script.At(0.0));
  client::BridgeSettings bridge;
  bridge.duration_s = kRunS;
  if (cell.blackout_ms > 0) proxy.Blackout(kBlackoutAtMs, cell.blackout_ms);
  const int64_t start = client::NowNs();
  const client::BridgeResult r = client::RunBridge(
      &device, haptic.get(), bridge, [&](double t) { device.set_hand_target(script.At(t)); });
  const bool survived = haptic->status().state == ConnectionState::kConnected;

  // Recovery: the first model after the blackout; a session that ended connects again.
  double recovery_ms = 0;
  const int64_t blackout_end = start + (kBlackoutAtMs + cell.blackout_ms) * 1'000'000LL;
  if (cell.blackout_ms > 0 && survived) {
    std::lock_guard lock(mutex);
    for (int64_t t : arrivals)
      if (t >= blackout_end) {
        recovery_ms = (t - blackout_end) * 1e-6;
        break;
      }
  }
  if (!survived) {
    const int64_t before = client::NowNs();
    haptic = std::make_unique<Client>(Via(proxy, hapfem::wire::Role::Haptic, key));
    ASSERT_TRUE(haptic->Connect(8000));
    hapfem::protocol::ProbePose pose;
    pose.pose =
        hapfem::wire::Pose(hapfem::wire::Vec3(0.35f, 0.0f, 0.1f), hapfem::wire::Quat(1, 0, 0, 0));
    for (int i = 0; i < 2000 && !haptic->contact_model(); ++i) {
      haptic->SendPose(pose);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE(haptic->contact_model());
    recovery_ms = (haptic->contact_model()->received_ns - before) * 1e-6;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the proxy drains

  const client::ClientStatus hs_status = haptic->status(), vs = viewer.status();
  const auto& contact =
      hs_status.counters.channels[static_cast<size_t>(hapfem::wire::Channel::Contact)];
  const std::string metrics = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  // The probe of the haptic session now (a new one after a reconnect may hold another slot).
  const std::optional<client::ContactSample> newest = haptic->contact_model();
  const int probe = newest ? newest->model.probe_id : 0;
  const auto of_probe = [&](const char* name) {
    return client::MetricValue(metrics, client::ProbeMetric(name, probe));
  };
  const double applied = of_probe("hapfem_probe_poses_total");
  const double gaps = of_probe("hapfem_probe_poses_lost_total");
  const double refused = of_probe("hapfem_probe_poses_reordered_total");
  const ProxyCounts up = proxy.to_server(), down = proxy.to_client();
  const auto dropped = [&](const char* reason) {
    return client::MetricValue(
        metrics, std::string("hapfem_datagrams_dropped_total{reason=\"") + reason + "\"}");
  };
  const double unauthenticated = dropped("unauthenticated"), replayed = dropped("replayed");
  double undecodable = 0;
  for (const char* reason : {"too_short", "too_long", "size_mismatch", "not_hapfem", "malformed",
                             "version", "unknown_message", "bad_value"})
    undecodable += dropped(reason);

  std::printf(
      "fault matrix [seed %u] %-44s | models sent %5llu delivered %5llu | poses out of order %u, "
      "refused as old or repeated %.0f, duplicates applied %.0f | frames %llu of %llu | "
      "survived %s, recovery %.0f ms | max F %.3f N, max dF %.3f N/tick | ledger %s | sealed: "
      "server dropped %.0f unauthenticated, %.0f replayed, %.0f undecodable; clients %llu\n",
      kSeed, cell.name, static_cast<unsigned long long>(contact.received + contact.lost),
      static_cast<unsigned long long>(contact.received), pose_went_back, survived ? refused : 0.0,
      survived ? std::max(0.0, applied + gaps - newest_pose) : 0.0,
      static_cast<unsigned long long>(vs.counters.frames_completed),
      static_cast<unsigned long long>(vs.frames_seen), survived ? "yes" : "no", recovery_ms,
      r.max_force_n, r.max_force_change_n,
      up.balanced() && down.balanced() ? "balanced" : "NOT balanced", unauthenticated, replayed,
      undecodable,
      static_cast<unsigned long long>(hs_status.counters.unauthenticated +
                                      vs.counters.unauthenticated));
  if (cell.sealed) {
    // Nothing changed or repeated gets past the box: no datagram reaches the decoder broken.
    EXPECT_EQ(undecodable, 0.0);
    if (cell.impairment.corrupt > 0) {
      EXPECT_GT(unauthenticated, 0.0);
    }
    if (cell.impairment.duplicate > 0) {
      EXPECT_GT(replayed, 0.0);
    }
  }

  if (!cell.corrupted) {
    EXPECT_EQ(pose_went_back, 0u);
  }
  if (survived && !cell.corrupted) {
    // Every pose the server applied was new: applied + gaps (counted from the first applied)
    // cannot exceed the newest sequence applied; a repeated pose applied would.
    EXPECT_LE(applied + gaps, static_cast<double>(newest_pose));
    EXPECT_GT(applied, 0.0);
  }
  EXPECT_EQ(survived, cell.survives);
  EXPECT_LE(r.max_force_n, 3.3 + 1e-6);         // the device's limit
  EXPECT_LE(r.max_force_change_n, 1.0 + 1e-6);  // the server's slew clamp per tick
  EXPECT_GT(r.max_force_n, 0.3);                // it did touch
  EXPECT_GT(vs.counters.frames_completed, 0u);
  EXPECT_TRUE(up.balanced() && down.balanced());
  if (cell.blackout_ms > 0) {
    EXPECT_LT(recovery_ms, 1000.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Cells, FaultMatrixTest, ::testing::ValuesIn(Cells()),
                         [](const ::testing::TestParamInfo<Cell>& test) {
                           std::string name;
                           for (const char* c = test.param.name; *c; ++c)
                             name += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
                           return std::to_string(test.index) + "_" + name;
                         });

}  // namespace
}  // namespace hapfem::reliability
