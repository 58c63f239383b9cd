#include "protocol/clock_sync.h"

#include <gtest/gtest.h>

#include <random>

namespace hapfem::protocol {
namespace {

// Synthetic exchange: the peer's clock runs 5 s ahead of ours; one-way delays of 1 ms each way
// plus queueing jitter of up to 3 ms, the peer holding each datagram 0.2 ms.
TEST(ClockSyncTest, RecoversOffsetAndRoundTripFromEchoes) {
  constexpr int64_t kOffset = 5'000'000'000, kDelay = 1'000'000, kHold = 200'000;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int64_t> jitter(0, 3'000'000);
  ClockSync sync;
  int64_t local = 1'000'000'000;
  for (int i = 1; i <= 200; ++i) {
    const int64_t t1 = local;                                // we send (local clock)
    const int64_t t2 = t1 + kDelay + jitter(rng) + kOffset;  // peer receives (peer clock)
    const int64_t t3 = t2 + kHold;                           // peer answers
    const int64_t t4 = t3 - kOffset + kDelay + jitter(rng);  // we receive
    Envelope e;
    e.sequence = i;
    e.send_time_ns = t3;
    e.echo_sequence = i;
    e.echo_send_time_ns = t1;
    e.echo_hold_ns = kHold;
    ASSERT_TRUE(sync.Add(e, t4));
    local = t4 + 1'000'000;
  }
  // The fastest of the last 8 samples: both jitters small; the offset error is half the
  // difference of the two one-way delays, below 1.5 ms here and much less in practice.
  EXPECT_NEAR(sync.offset_ns(), kOffset, 1'500'000);
  EXPECT_GE(sync.min_rtt_ns(), 2 * kDelay);
  EXPECT_LE(sync.min_rtt_ns(), 2 * kDelay + 6'000'000);
  // Mean round trip: 2 ms + two jitters of mean 1.5 ms = 5 ms.
  EXPECT_NEAR(sync.smoothed_rtt_ns(), 5'000'000, 1'500'000);
  EXPECT_GT(sync.rtt_variation_ns(), 0);
  EXPECT_NEAR(sync.ToLocal(kOffset + 123), 123, 1'500'000);
}

TEST(ClockSyncTest, ExactWithSymmetricDelays) {
  // Peer clock = local + 10,000 ns; 30 ns each way; the peer holds the datagram 20 ns.
  ClockSync sync;
  Envelope e;
  e.echo_sequence = 1;
  e.echo_send_time_ns = 100;  // t1, local
  e.send_time_ns = 10'150;    // t3 = t2 + 20, t2 = 100 + 30 + 10,000 (peer clock)
  e.echo_hold_ns = 20;
  ASSERT_TRUE(sync.Add(e, 180));  // t4 = t3 - 10,000 + 30
  EXPECT_EQ(sync.smoothed_rtt_ns(), 60);
  EXPECT_EQ(sync.offset_ns(), 10'000);
}

TEST(ClockSyncTest, IgnoresEnvelopesWithoutEchoOrWithNegativeRoundTrip) {
  ClockSync sync;
  Envelope e;
  EXPECT_FALSE(sync.Add(e, 1000));  // echo_sequence 0: nothing echoed yet
  e.echo_sequence = 3;
  e.echo_send_time_ns = 5000;
  e.send_time_ns = 100;
  e.echo_hold_ns = 0;
  EXPECT_FALSE(sync.Add(e, 4000));  // received before it was sent: reordered or clock step
  EXPECT_FALSE(sync.valid());
}

}  // namespace
}  // namespace hapfem::protocol
