// Issue 9's faults in the step (docs/RELIABILITY.md), through the daemon's test hooks
// (testing.fault_injection, the InjectNaN and InjectStall commands): a haptic session presses
// into the beam with about 2 N when a node of the body turns NaN, and again when the
// simulation thread stalls for 200 ms. Each time the force on the wire must reach zero within
// the stated time, the ticks must be accounted exactly (every Stats: run + missed = tick + 1;
// the stall's ticks all missed), and the force must come back only through the arming ramp:
// zero while the probe stays in the body, then, after the probe left and pressed again, what
// it was before. 127.0.0.1 only; bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "paced_poses.h"

namespace hapfem::reliability {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::Received;
using server::testing::UdpTestClient;

constexpr double kMaxChangeNPerTick = 1.0;  // [force] max_change_n_per_tick
constexpr int kHoldTicks = 5, kRampTicks = 50;
constexpr int kStallMs = 200;

protocol::Command Inject(wire::CommandKind kind, uint32_t id, const char* argument = "") {
  protocol::Command c;
  c.command_id = id;
  c.kind = kind;
  c.argument.Assign(argument);
  return c;
}

// The first model at or after index `from` for which pred holds; models.size() if none.
template <typename Pred>
size_t Find(const std::vector<ModelSeen>& models, size_t from, Pred pred) {
  while (from < models.size() && !pred(models[from])) ++from;
  return from;
}

struct Session {
  DaemonProcess daemon{DaemonConfigText("[testing]\nfault_injection = true\n")};
  UdpTestClient client{daemon.udp_port()};
  PacedPoses poses{&client};

  bool Connect() {
    return server::testing::Welcomed(client.Handshake(
        client.MakeHello(wire::Role::Haptic, {wire::StreamRate(wire::Stream::Stats, 10)})));
  }
  // Arms the guard out of the body, then presses until the force settles. @returns it.
  double PressAndSettle() {
    poses.HoldForModels(100, Away());
    poses.HoldForModels(600, Press());
    return poses.models().back().force_n.norm();
  }
};

TEST(StepFaultsTest, ANaNInTheBodyZeroesTheForceWhichComesBackThroughTheArmingRamp) {
  Session s;
  ASSERT_TRUE(s.daemon.running());
  ASSERT_TRUE(s.Connect());
  const double before = s.PressAndSettle();
  ASSERT_GT(before, 1.0);

  const size_t start = s.poses.models().size();
  s.client.Send(wire::Channel::Control, Inject(wire::CommandKind::InjectNaN, 1));
  s.poses.Hold(300, Press());
  const std::vector<ModelSeen>& m = s.poses.models();
  const size_t fault =
      Find(m, start, [](const ModelSeen& x) { return x.Has(wire::ContactFlags::ResetHappened); });
  ASSERT_LT(fault, m.size()) << "no model reports the reset";
  // The reset tick holds the last force (a missed tick); then the guard, disarmed by the reset,
  // slews to zero: zero after at most 1 + ceil(F / max change) ticks run. Counted in models
  // (one per tick run, fewer if the network thread skipped one): ticks the loop missed hold the
  // force and do not count.
  const int64_t stated_ticks = 1 + static_cast<int64_t>(std::ceil(before / kMaxChangeNPerTick));
  const size_t zero = Find(m, fault, [](const ModelSeen& x) { return x.force_n.isZero(0.0); });
  ASSERT_LT(zero, m.size());
  EXPECT_LE(static_cast<int64_t>(zero - fault), stated_ticks);
  // And zero, arming, for as long as the probe stays in the body.
  for (size_t i = zero; i < m.size(); ++i) {
    EXPECT_TRUE(m[i].force_n.isZero(0.0)) << "tick " << m[i].tick;
    EXPECT_TRUE(m[i].Has(wire::ContactFlags::Arming)) << "tick " << m[i].tick;
  }
  const size_t zero_while_pressed = m.size() - zero;
  const double after = s.PressAndSettle();
  const std::string metrics = client::HttpGet("127.0.0.1", s.daemon.http_port(), "/metrics");
  const double resets = client::MetricValue(metrics, "hapfem_solver_resets_total");
  std::printf(
      "NaN injection: force %.3f N before; zero %zu models (%lld ticks) after the reset tick "
      "(stated: %lld ticks run); "
      "%zu models at zero while pressed; %.3f N after leaving and pressing again; solver resets "
      "%.0f; max change %.3f N/tick\n",
      before, zero - fault, static_cast<long long>(m[zero].tick - m[fault].tick),
      static_cast<long long>(stated_ticks), zero_while_pressed, after, resets,
      MaxChangePerTick(s.poses.models()));
  EXPECT_EQ(resets, 1.0);
  EXPECT_NEAR(after, before, 0.05 * before);
  EXPECT_LE(MaxChangePerTick(s.poses.models()), kMaxChangeNPerTick + 1e-4);
  ASSERT_EQ(s.poses.results().size(), 1u);
  EXPECT_EQ(s.poses.results()[0].error, wire::ErrorCode::None);
}

TEST(StepFaultsTest, AStallIsCountedTickForTickAndTheForceResumesFromZero) {
  Session s;
  ASSERT_TRUE(s.daemon.running());
  ASSERT_TRUE(s.Connect());
  const double before = s.PressAndSettle();
  ASSERT_GT(before, 1.0);

  const size_t start = s.poses.models().size();
  const size_t stats_start = s.poses.stats().size();
  s.client.Send(wire::Channel::Control, Inject(wire::CommandKind::InjectStall, 2, "200"));
  // Press on until the result (sent once the stalled tick is done, bounded by 3 s), and 300 ms
  // more.
  for (int i = 0; i < 30 && s.poses.results().empty(); ++i) s.poses.Hold(100, Press());
  ASSERT_EQ(s.poses.results().size(), 1u);
  EXPECT_EQ(s.poses.results()[0].error, wire::ErrorCode::None);
  s.poses.Hold(300, Press());
  // The stall: the widest gap between the ticks of consecutive models, from the last one
  // before the command on (the stall may begin before another model came).
  const std::vector<ModelSeen>& m = s.poses.models();
  ASSERT_GT(start, 0u);
  size_t resumed = start;
  for (size_t i = start; i < m.size(); ++i) {
    if (m[i].tick - m[i - 1].tick > m[resumed].tick - m[resumed - 1].tick) resumed = i;
  }
  ASSERT_LT(resumed, m.size());
  const int64_t gap = m[resumed].tick - m[resumed - 1].tick;
  EXPECT_GE(gap, kStallMs);
  // Longer than the hold and the ramp: the first force after the stall is zero, and stays so
  // (arming) while the probe is in the body.
  ASSERT_GT(gap, kHoldTicks + kRampTicks);
  EXPECT_GT(m[resumed - 1].force_n.norm(), 1.0);
  for (size_t i = resumed; i < m.size(); ++i) {
    EXPECT_TRUE(m[i].force_n.isZero(0.0)) << "tick " << m[i].tick;
    EXPECT_TRUE(m[i].Has(wire::ContactFlags::Arming)) << "tick " << m[i].tick;
  }

  // The accounting: every Stats adds up, and the stall's ticks were missed, not run.
  const std::vector<protocol::Stats>& st = s.poses.stats();
  ASSERT_GT(st.size(), stats_start + 1);
  for (const protocol::Stats& x : st) EXPECT_EQ(x.ticks_run + x.ticks_missed, x.sim_tick + 1);
  uint64_t most_missed_between = 0;
  // From the last Stats before the command on.
  ASSERT_GT(stats_start, 0u);
  for (size_t i = stats_start; i < st.size(); ++i) {
    most_missed_between =
        std::max(most_missed_between, st[i].ticks_missed - st[i - 1].ticks_missed);
  }
  EXPECT_GE(most_missed_between, static_cast<uint64_t>(kStallMs - 1)) << [&] {
    std::string all = "stall between ticks " + std::to_string(m[resumed - 1].tick) + " and " +
                      std::to_string(m[resumed].tick) + "; Stats (tick, run, missed):";
    for (size_t i = stats_start - 1; i < st.size(); ++i) {
      all += " (" + std::to_string(st[i].sim_tick) + ", " + std::to_string(st[i].ticks_run) + ", " +
             std::to_string(st[i].ticks_missed) + ")";
    }
    return all;
  }();

  const double after = s.PressAndSettle();
  std::printf(
      "stall injection (%d ms): models %lld ticks apart across it, the first after it %.3f N "
      "(%.3f N before); %zu Stats, each ticks_run + ticks_missed = sim_tick + 1; up to %llu "
      "ticks missed between two; %.3f N after leaving and pressing again; max change %.3f "
      "N/tick\n",
      kStallMs, static_cast<long long>(gap), m[resumed].force_n.norm(), before, st.size(),
      static_cast<unsigned long long>(most_missed_between), after,
      MaxChangePerTick(s.poses.models()));
  EXPECT_NEAR(after, before, 0.05 * before);
  EXPECT_LE(MaxChangePerTick(s.poses.models()), kMaxChangeNPerTick + 1e-4);
}

TEST(StepFaultsTest, FaultInjectionIsRefusedUnlessConfigured) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient client(daemon.udp_port());
  ASSERT_TRUE(client.Handshake(client.MakeHello(wire::Role::Haptic, {})));
  client.Send(wire::Channel::Control, Inject(wire::CommandKind::InjectNaN, 7));
  const std::optional<Received> r = client.ReceiveUntil(
      [](const Received& x) {
        return std::holds_alternative<protocol::CommandResult>(x.datagram.message);
      },
      3000);
  ASSERT_TRUE(r);
  const auto& result = std::get<protocol::CommandResult>(r->datagram.message);
  EXPECT_EQ(result.command_id, 7u);
  EXPECT_EQ(result.error, wire::ErrorCode::NotAllowed);
  EXPECT_EQ(result.detail.view(), "fault injection is off (testing.fault_injection)");
}

}  // namespace
}  // namespace hapfem::reliability
