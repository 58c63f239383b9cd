#include "server/tick_schedule.h"

#include <gtest/gtest.h>

#include <random>

namespace hapfem::server {
namespace {

constexpr int64_t kStart = 5'000'000'000, kPeriod = 1'000'000;  // 1 kHz

TEST(TickScheduleTest, OnTimeTicksRunInOrder) {
  TickSchedule s(kStart, kPeriod, kPeriod / 4);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(s.next_deadline_ns(), kStart + k * kPeriod);
    const TickSchedule::Tick t = s.Begin(s.next_deadline_ns() + 50'000);  // woke 50 us late
    EXPECT_EQ(t.index, k);
    EXPECT_EQ(t.missed, 0);
    EXPECT_EQ(t.lateness_ns, 50'000);
    EXPECT_FALSE(t.late);
  }
  EXPECT_EQ(s.ticks_run(), 10);
  EXPECT_EQ(s.ticks_missed(), 0);
}

TEST(TickScheduleTest, AnOverrunSkipsTheTicksItCoveredAndDoesNotCatchUp) {
  TickSchedule s(kStart, kPeriod, kPeriod / 4);
  s.Begin(kStart);  // tick 0
  // Tick 0 overran: the loop is ready again 3.6 periods after the start. Ticks 1, 2 were due
  // and passed; tick 3 is the newest due: it runs (0.6 periods late), 1 and 2 are missed.
  const TickSchedule::Tick t = s.Begin(kStart + 3 * kPeriod + 600'000);
  EXPECT_EQ(t.index, 3);
  EXPECT_EQ(t.missed, 2);
  EXPECT_EQ(t.lateness_ns, 600'000);
  EXPECT_TRUE(t.late);
  EXPECT_EQ(s.next_deadline_ns(), kStart + 4 * kPeriod);  // back on the grid, no burst
  EXPECT_EQ(s.ticks_run() + s.ticks_missed(), s.ExpectedTicks(kStart + 3 * kPeriod + 600'000));
}

TEST(TickScheduleTest, RunPlusMissedAlwaysEqualsTheTicksDue) {
  // A jittery sleeper: wakes 0-4 ms late (as this shared machine can), sometimes overruns.
  std::mt19937 rng(42);
  std::uniform_int_distribution<int64_t> oversleep(0, 4'000'000), step(100'000, 1'500'000);
  TickSchedule s(kStart, kPeriod, kPeriod / 4);
  int64_t now = kStart;
  for (int i = 0; i < 100'000; ++i) {
    now = std::max(now, s.next_deadline_ns()) + oversleep(rng) / (i % 7 == 0 ? 1 : 40);
    const TickSchedule::Tick t = s.Begin(now);
    ASSERT_GE(t.lateness_ns, 0);
    ASSERT_LT(t.lateness_ns, kPeriod);  // a tick never starts after its successor was due
    ASSERT_EQ(s.ticks_run() + s.ticks_missed(), s.ExpectedTicks(now)) << i;
    now += step(rng);  // the step itself
  }
  EXPECT_GT(s.ticks_missed(), 0);
  EXPECT_GT(s.ticks_late(), 0);
}

TEST(TickScheduleTest, NothingIsDueBeforeTheStart) {
  const TickSchedule s(kStart, kPeriod, kPeriod / 4);
  EXPECT_EQ(s.ExpectedTicks(kStart - 1), 0);
  EXPECT_EQ(s.ExpectedTicks(kStart), 1);
  EXPECT_EQ(s.ExpectedTicks(kStart + kPeriod - 1), 1);
  EXPECT_EQ(s.ExpectedTicks(kStart + kPeriod), 2);
}

}  // namespace
}  // namespace hapfem::server
