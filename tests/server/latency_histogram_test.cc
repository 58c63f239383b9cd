#include "server/latency_histogram.h"

#include <gtest/gtest.h>

#include "../solver/allocation_counter.h"

namespace hapfem::server {
namespace {

TEST(LatencyHistogramTest, QuantilesAreExactToOneMicrosecond) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.Record(i * 1'000 - 500);  // 0.5 us .. 999.5 us
  EXPECT_EQ(h.count(), 1000);
  EXPECT_EQ(h.QuantileNs(0.5), 500'000);
  EXPECT_EQ(h.QuantileNs(0.99), 990'000);
  EXPECT_EQ(h.QuantileNs(0.999), 999'000);
  EXPECT_EQ(h.QuantileNs(1.0), 999'500);  // capped at the exact maximum
  EXPECT_EQ(h.max_ns(), 999'500);
}

TEST(LatencyHistogramTest, LongDurationsGoToOverflowAndKeepTheirMaximum) {
  LatencyHistogram h;
  for (int i = 0; i < 99; ++i) h.Record(100'000);
  h.Record(3'000'000'000);  // a 3 s stall
  EXPECT_EQ(h.QuantileNs(0.5), 101'000);
  EXPECT_EQ(h.QuantileNs(1.0), 3'000'000'000);
  h.Record(-5);  // clock oddities count as zero
  EXPECT_EQ(h.QuantileNs(0.0), 1'000);
  h.Clear();
  EXPECT_EQ(h.count(), 0);
  EXPECT_EQ(h.QuantileNs(0.99), 0);
}

TEST(LatencyHistogramTest, RecordAllocatesNothing) {
  LatencyHistogram h;
  const testing::AllocationScope scope;
  for (int i = 0; i < 10'000; ++i) h.Record(i * 37);
  EXPECT_EQ(scope.count(), 0);
}

TEST(LatencyHistogramTest, SnapshotsGiveTheQuantilesOfAWindow) {
  LatencyHistogram h;
  for (int i = 0; i < 100; ++i) h.Record(900'000);  // an old window of slow ticks
  HistogramSnapshot before, after;
  h.CopyTo(&before);
  for (int i = 0; i < 100; ++i) h.Record(100'000);
  h.CopyTo(&after);
  EXPECT_EQ(after.count() - before.count(), 100);
  EXPECT_EQ(after.QuantileSinceNs(before, 0.99, h.max_ns()), 101'000);
  EXPECT_EQ(h.QuantileNs(0.99), 900'000);  // the whole history: the slow ones (exact maximum)
  EXPECT_NEAR(h.sum_seconds(), 100 * 0.9e-3 + 100 * 0.1e-3, 1e-12);
}

}  // namespace
}  // namespace hapfem::server
