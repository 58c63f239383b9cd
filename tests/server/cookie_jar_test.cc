#include "server/cookie_jar.h"

#include <gtest/gtest.h>

#include "protocol/control_channel.h"
#include "server/rate_limiter.h"

namespace hapfem::server {
namespace {

using protocol::ControlReceiver;
using protocol::ControlSender;
using protocol::SequenceNewer;

const asio::ip::udp::endpoint kPeer(asio::ip::make_address("127.0.0.1"), 40000);

TEST(CookieJarTest, CookieIsValidForItsAddressAndPortWithinItsLifetime) {
  CookieJar jar(5000, 1'000);
  const Cookie c = jar.Make(kPeer, 1'000);
  EXPECT_EQ(jar.Check(c, kPeer, 1'000), CookieJar::Verdict::kValid);
  EXPECT_EQ(jar.Check(c, kPeer, 5'999), CookieJar::Verdict::kValid);
  EXPECT_EQ(jar.Check(c, kPeer, 6'001), CookieJar::Verdict::kExpired);
  const asio::ip::udp::endpoint other_port(kPeer.address(), 40001);
  const asio::ip::udp::endpoint other_host(asio::ip::make_address("127.0.0.2"), 40000);
  EXPECT_EQ(jar.Check(c, other_port, 1'000), CookieJar::Verdict::kInvalid);
  EXPECT_EQ(jar.Check(c, other_host, 1'000), CookieJar::Verdict::kInvalid);
}

TEST(CookieJarTest, ForgedOrAlteredCookiesAreInvalid) {
  CookieJar jar(5000, 0);
  Cookie c = jar.Make(kPeer, 100);
  Cookie forged{};
  EXPECT_EQ(jar.Check(forged, kPeer, 100), CookieJar::Verdict::kInvalid);
  c[0] ^= 1;  // a later issue time, to extend its life
  EXPECT_EQ(jar.Check(c, kPeer, 100), CookieJar::Verdict::kInvalid);
  EXPECT_EQ(jar.Check(std::span<const uint8_t>(c.data(), 16), kPeer, 100),
            CookieJar::Verdict::kInvalid);
}

TEST(CookieJarTest, CookiesOfThePreviousKeyStayValidAfterOneRotationOnly) {
  CookieJar jar(1000, 0);
  const Cookie c = jar.Make(kPeer, 900);
  jar.Make(kPeer, 1'000);  // rotates the key
  EXPECT_EQ(jar.Check(c, kPeer, 1'500), CookieJar::Verdict::kValid);
  jar.Make(kPeer, 2'000);  // rotates again: the cookie's key is gone
  EXPECT_EQ(jar.Check(c, kPeer, 1'800), CookieJar::Verdict::kInvalid);
}

TEST(RateLimiterTest, BucketRefillsAtItsRateUpToItsBurst) {
  TokenBucket bucket(1000.0, 3.0);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(bucket.TryTake(0));
  EXPECT_FALSE(bucket.TryTake(0));
  EXPECT_FALSE(bucket.TryTake(500'000));  // half a token
  EXPECT_TRUE(bucket.TryTake(1'000'000));
  EXPECT_EQ((bucket.TryTake(1'000'000'000) + bucket.TryTake(1'000'000'000) +
             bucket.TryTake(1'000'000'000) + bucket.TryTake(1'000'000'000)),
            3);  // refilled to the burst, no more
}

TEST(RateLimiterTest, SourcesHaveBucketsOfTheirOwn) {
  SourceRateLimiter limiter(10.0, 2.0);
  const asio::ip::address a = asio::ip::make_address("127.0.0.1");
  const asio::ip::address b = asio::ip::make_address("127.0.0.9");
  EXPECT_TRUE(limiter.Allow(a, 0));
  EXPECT_TRUE(limiter.Allow(a, 0));
  EXPECT_FALSE(limiter.Allow(a, 0));
  EXPECT_TRUE(limiter.Allow(b, 0));  // (unless the two collide in the table: 1 in 4096)
}

TEST(ControlChannelTest, KeptDatagramsAreRetransmittedWithBackoffUntilAcknowledged) {
  ControlSender sender(2);
  const uint8_t bytes[3] = {1, 2, 3};
  ASSERT_TRUE(sender.Keep(bytes, 0, 0));  // sequence 2, timeout 20 ms (the minimum)
  EXPECT_EQ(sender.newest_sequence(), 2u);
  int sent = 0;
  const auto count = [&](uint32_t sequence, std::span<const uint8_t>) {
    EXPECT_EQ(sequence, 2u);
    ++sent;
  };
  EXPECT_TRUE(sender.Retransmit(19'000'000, count));
  EXPECT_EQ(sent, 0);
  EXPECT_TRUE(sender.Retransmit(20'000'000, count));
  EXPECT_EQ(sent, 1);
  EXPECT_TRUE(sender.Retransmit(50'000'000, count));  // next due at 20 + 40 ms
  EXPECT_EQ(sent, 1);
  EXPECT_TRUE(sender.Retransmit(60'000'000, count));
  EXPECT_EQ(sent, 2);
  sender.Acknowledge(2);
  EXPECT_TRUE(sender.Retransmit(10'000'000'000, count));
  EXPECT_EQ(sent, 2);
}

TEST(ControlChannelTest, UnacknowledgedDatagramLosesTheSessionAfterTenRetransmissions) {
  ControlSender sender(1);
  const uint8_t bytes[1] = {0};
  ASSERT_TRUE(sender.Keep(bytes, 0, 0));
  int sent = 0;
  bool alive = true;
  for (int64_t t = 0; t < 100'000'000'000 && alive; t += 10'000'000)
    alive = sender.Retransmit(t, [&](uint32_t, std::span<const uint8_t>) { ++sent; });
  EXPECT_FALSE(alive);
  EXPECT_EQ(sent, ControlSender::kMaxTransmissions - 1);
}

TEST(ControlChannelTest, ReceiverProcessesInOrderAndRecognisesRepeats) {
  ControlReceiver receiver(3);
  EXPECT_EQ(receiver.Classify(3), ControlReceiver::Order::kNext);
  EXPECT_EQ(receiver.Classify(4), ControlReceiver::Order::kAhead);
  EXPECT_EQ(receiver.Classify(2), ControlReceiver::Order::kDuplicate);
  receiver.Advance();
  EXPECT_EQ(receiver.ack(), 3u);
  EXPECT_EQ(receiver.Classify(3), ControlReceiver::Order::kDuplicate);
  EXPECT_TRUE(SequenceNewer(1, 0xFFFFFFFFu));  // across the wrap
}

}  // namespace
}  // namespace hapfem::server
