#include "server/simulation.h"

#include <algorithm>
#include <functional>

#include <gtest/gtest.h>

#include "../solver/allocation_counter.h"
#include "test_scene.h"

namespace hapfem::server {
namespace {

constexpr int64_t kPeriodNs = 1'000'000;

// Simulated time: sleeping jumps to the deadline (plus a set wake-up delay); the body's work
// takes whatever the test says.
class FakeClock final : public Clock {
 public:
  int64_t NowNs() override { return now_ns; }
  void SleepUntilNs(int64_t deadline_ns) override {
    now_ns = std::max(now_ns, deadline_ns) + wake_delay_ns;
  }
  int64_t now_ns = 1'000'000'000;
  int64_t wake_delay_ns = 0;
};

// Runs the simulation on the fake clock; before each tick it may feed a pose and after it
// advances the clock by the tick's cost and keeps the output.
class Harness final : public TickBody {
 public:
  explicit Harness(FakeClock* clock, int64_t pose_until_tick = INT64_MAX)
      : clock_(clock), pose_until_tick_(pose_until_tick) {
    SimulationSettings s;
    s.pose_timeout_ns = 5 * kPeriodNs;
    sim_ = std::make_unique<Simulation>(s, testing::SmallBeam(), &metrics);
  }

  void RunTick(const TickSchedule::Tick& tick, int64_t start_ns) noexcept override {
    if (haptic && tick.index < pose_until_tick_) {
      ProbeInput& in = sim_->probe_slot(0).write_slot();
      in.session_id = 42;
      in.pose_sequence = static_cast<uint32_t>(tick.index + 1);
      in.received_ns = start_ns;
      // From 2 mm above the tip's top face to 4 mm into it over the first 60 ticks.
      const double depth = -0.002 + 0.006 * std::min<double>(tick.index, 60) / 60.0;
      in.position_m = Vec3(0.4, 0.0, 0.05 + 0.02 - depth);
      in.guard = guard;
      sim_->probe_slot(0).Publish();
    }
    sim_->RunTick(tick, start_ns);
    ASSERT_TRUE(sim_->outputs().Update());
    last = sim_->outputs().read_slot();
    forces.push_back(last.probes[0].force_n.z());
    flags.push_back(last.probes[0].flags);
    clock_->now_ns += cost_ns(tick.index);
  }
  bool finished() const override { return sim_->finished(); }

  std::function<int64_t(int64_t)> cost_ns = [](int64_t) { return 100'000; };
  bool haptic = true;
  ForceGuardSettings guard{
      .hold_ticks = 5, .ramp_ticks = 10, .max_force_n = 10, .max_change_n = 10};
  LoopMetrics metrics;
  TickOutput last;
  std::vector<double> forces;
  std::vector<uint32_t> flags;
  Simulation& sim() { return *sim_; }

 private:
  FakeClock* clock_;
  int64_t pose_until_tick_;
  std::unique_ptr<Simulation> sim_;
};

void RunTicks(FakeClock* clock, Harness* h, int64_t ticks) {
  const std::atomic<bool> stop{false};
  RunFixedRateLoop(clock, {.period_ns = kPeriodNs, .max_ticks = ticks}, h, &h->metrics, &stop);
}

TEST(SimulationTest, OverrunsAreSkippedNotCaughtUpAndEveryTickIsAccounted) {
  FakeClock clock;
  const int64_t start_ns = clock.now_ns;
  Harness h(&clock);
  // Tick 10 takes 3.5 periods: when it ends 11, 12 and 13 are due; 13 runs (late), 11 and 12
  // are skipped.
  h.cost_ns = [](int64_t tick) { return tick == 10 ? 3'500'000 : 100'000; };
  RunTicks(&clock, &h, 100);
  EXPECT_EQ(h.metrics.ticks_missed.load(), 2);
  EXPECT_EQ(h.metrics.ticks_late.load(), 1);
  EXPECT_EQ(h.metrics.ticks_run.load() + h.metrics.ticks_missed.load(), 100);
  const int64_t expected = (clock.now_ns - (start_ns + kPeriodNs)) / kPeriodNs + 1;
  EXPECT_EQ(h.metrics.ticks_run.load() + h.metrics.ticks_missed.load(), expected);
  EXPECT_EQ(h.metrics.step_time.count(), h.metrics.ticks_run.load());
  EXPECT_EQ(h.metrics.step_time.max_ns(), 3'500'000);
  // Tick 13 started 2.5 ms after tick 11's deadline (the first it skipped).
  EXPECT_EQ(h.metrics.period_error.max_ns(), 2'500'000);
}

TEST(SimulationTest, LateWakeUpsAreCountedLate) {
  FakeClock clock;
  clock.wake_delay_ns = 300'000;  // beyond the 250 us threshold
  Harness h(&clock);
  RunTicks(&clock, &h, 20);
  EXPECT_EQ(h.metrics.ticks_late.load(), 20);
  EXPECT_EQ(h.metrics.ticks_missed.load(), 0);
  EXPECT_EQ(h.metrics.period_error.QuantileNs(0.5), 300'000);
}

TEST(SimulationTest, ProbePushingInGetsAnUpwardForce) {
  FakeClock clock;
  Harness h(&clock);
  RunTicks(&clock, &h, 300);
  // The beam springs away and comes back: the force is upward (or zero) at every tick.
  EXPECT_GT(*std::max_element(h.forces.begin(), h.forces.end()), 0.1);
  EXPECT_GE(*std::min_element(h.forces.begin(), h.forces.end()), 0.0);
  EXPECT_TRUE(h.flags.back() & static_cast<uint32_t>(wire::ContactFlags::InContact));
  EXPECT_EQ(h.last.probes[0].session_id, 42u);
  EXPECT_EQ(h.last.probes[0].pose_sequence, 300u);
}

TEST(SimulationTest, StalePoseHoldsTheForceThenRampsItToZero) {
  FakeClock clock;
  Harness h(&clock, /*pose_until_tick=*/200);
  RunTicks(&clock, &h, 240);
  const auto ramping = static_cast<uint32_t>(wire::ContactFlags::RampingDown);
  // The last pose (tick 199) times out after 5 ticks (pose_timeout_ns); from then the guard
  // holds the last fresh force for 5 ticks and ramps it to zero over 10.
  int first_stale = -1;
  for (int t = 200; t < 240; ++t)
    if ((h.flags[t] & ramping) && first_stale < 0) first_stale = t;
  ASSERT_EQ(first_stale, 205);
  const double held = h.forces[first_stale - 1];
  ASSERT_GT(held, 0.1);
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(h.forces[first_stale + k], held) << k;
  for (int k = 1; k <= 10; ++k)
    EXPECT_NEAR(h.forces[first_stale + 4 + k], held * (1.0 - k / 10.0), 1e-12) << k;
  EXPECT_EQ(h.forces.back(), 0.0);
}

TEST(SimulationTest, ShutDownRampsEveryForceToZeroAndFinishes) {
  FakeClock clock;
  Harness h(&clock);
  RunTicks(&clock, &h, 200);
  ASSERT_GT(h.forces.back(), 0.1);
  ASSERT_TRUE(h.sim().commands().TryPush({.kind = SimCommand::Kind::kShutDown, .serial = 1}));
  RunTicks(&clock, &h, 100);
  EXPECT_TRUE(h.sim().finished());
  EXPECT_TRUE(h.last.shut_down);
  EXPECT_EQ(h.last.commands_applied, 1u);
  EXPECT_EQ(h.forces.back(), 0.0);
  EXPECT_LE(h.forces.size(), 200u + 12u);  // no hold: ramp_ticks (10) and the last zero
}

TEST(SimulationTest, PauseStopsTheBodyButKeepsTheContactForce) {
  FakeClock clock;
  Harness h(&clock);
  RunTicks(&clock, &h, 100);
  ASSERT_TRUE(h.sim().commands().TryPush({.kind = SimCommand::Kind::kPause, .serial = 1}));
  RunTicks(&clock, &h, 1);
  const double force_at_pause = h.forces.back();
  RunTicks(&clock, &h, 20);
  EXPECT_TRUE(h.last.paused);
  EXPECT_TRUE(h.flags.back() & static_cast<uint32_t>(wire::ContactFlags::Paused));
  EXPECT_DOUBLE_EQ(h.forces.back(), force_at_pause);  // nothing moves, the force is constant
}

TEST(SimulationTest, EveryBodyResetIsCountedAndFlaggedOnItsTickOnly) {
  FakeClock clock;
  Harness h(&clock);
  RunTicks(&clock, &h, 100);
  EXPECT_EQ(h.last.body_resets, 0u);
  const auto reset = static_cast<uint32_t>(wire::ContactFlags::ResetHappened);
  // A commanded reset, then a numerical fault the solver resets from: two resets, each
  // flagged on its own tick, and counted for the network thread, which may skip that tick's
  // output and flags the next contact model it sends instead.
  ASSERT_TRUE(h.sim().commands().TryPush({.kind = SimCommand::Kind::kReset, .serial = 1}));
  RunTicks(&clock, &h, 10);
  EXPECT_EQ(h.last.body_resets, 1u);
  ASSERT_TRUE(h.sim().commands().TryPush({.kind = SimCommand::Kind::kInjectNaN, .serial = 2}));
  RunTicks(&clock, &h, 10);
  EXPECT_EQ(h.last.body_resets, 2u);
  EXPECT_EQ(h.metrics.resets.load(), 1);  // the solver's own
  std::vector<size_t> flagged;
  for (size_t t = 0; t < h.flags.size(); ++t)
    if (h.flags[t] & reset) flagged.push_back(t);
  EXPECT_EQ(flagged, (std::vector<size_t>{100, 110}));
}

TEST(SimulationTest, TicksAllocateNothing) {
  FakeClock clock;
  Harness h(&clock);
  h.forces.reserve(1000);
  h.flags.reserve(1000);
  RunTicks(&clock, &h, 50);
  const hapfem::testing::AllocationScope scope;
  RunTicks(&clock, &h, 200);
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace hapfem::server
