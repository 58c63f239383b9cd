#include "server/handshake_gate.h"

#include <gtest/gtest.h>

#include <array>

namespace hapfem::server {
namespace {

constexpr int64_t kMs = 1'000'000, kS = 1'000'000'000;

asio::ip::udp::endpoint Peer(const char* address, uint16_t port) {
  return {asio::ip::make_address(address), port};
}

SessionSettings Sessions() {
  SessionSettings s;
  s.cookie_lifetime_ms = 5000;
  s.max_pending_handshakes = 4096;
  s.source_handshakes_per_s = 4;
  return s;
}

TEST(HandshakeGateTest, AFloodingSourceGetsItsShareAndTheOthersStillGetAnswers) {
  HandshakeGate gate(Sessions(), 30, 0);
  const auto flooder = Peer("127.0.0.1", 4000), client = Peer("127.0.0.1", 4001);
  int flooder_answers = 0, client_answers = 0, client_asked = 0;
  // 10 s of simulated time: the flooder asks every 0.1 ms (10k/s), the client once a second.
  for (int64_t t = 0; t < 10 * kS; t += kMs / 10) {
    flooder_answers += gate.TakeReplyBudget(flooder, t);
    if (t % kS == 0) {
      ++client_asked;
      client_answers += gate.TakeReplyBudget(client, t);
    }
  }
  // Its burst of 8, then 4 a second.
  EXPECT_LE(flooder_answers, 8 + 4 * 10 + 1);
  EXPECT_GE(flooder_answers, 4 * 10);
  EXPECT_EQ(client_answers, client_asked);
}

TEST(HandshakeGateTest, ManySourcesShareATotalOfAboutMaxPendingPerCookieLifetime) {
  SessionSettings s = Sessions();
  s.max_pending_handshakes = 100;  // 20 a second in all, a burst of 100
  HandshakeGate gate(s, 30, 0);
  int answers = 0;
  // 5,000 sources, one Hello each, over 5 s.
  for (int i = 0; i < 5000; ++i) {
    const int64_t t = i * kMs;
    answers += gate.TakeReplyBudget(Peer("10.0.0.1", static_cast<uint16_t>(1000 + i)), t);
  }
  EXPECT_LE(answers, 100 + 20 * 5 + 1);
  EXPECT_GE(answers, 100 + 20 * 5 - 1);
}

TEST(HandshakeGateTest, ACookieIsForItsAddressAndPortAndItsLifetime) {
  HandshakeGate gate(Sessions(), 30, 0);
  const auto client = Peer("127.0.0.1", 4001);
  const Cookie cookie = gate.IssueCookie(client, 1 * kS);
  EXPECT_EQ(gate.CheckCookie(cookie, client, 2 * kS), CookieJar::Verdict::kValid);
  EXPECT_EQ(gate.CheckCookie(cookie, Peer("127.0.0.1", 4002), 2 * kS),
            CookieJar::Verdict::kInvalid);
  EXPECT_EQ(gate.CheckCookie(cookie, Peer("127.0.0.2", 4001), 2 * kS),
            CookieJar::Verdict::kInvalid);
  EXPECT_EQ(gate.CheckCookie(cookie, client, 1 * kS + 4999 * kMs), CookieJar::Verdict::kValid);
  EXPECT_EQ(gate.CheckCookie(cookie, client, 1 * kS + 5001 * kMs), CookieJar::Verdict::kExpired);
  Cookie forged = cookie;
  forged.back() ^= 1;
  EXPECT_EQ(gate.CheckCookie(forged, client, 2 * kS), CookieJar::Verdict::kInvalid);
}

TEST(HandshakeGateTest, ACookieThatOpenedASessionIsRememberedWhileItCouldStillBeValid) {
  HandshakeGate gate(Sessions(), 30, 0);
  const auto client = Peer("127.0.0.1", 4001);
  const Cookie cookie = gate.IssueCookie(client, 0);
  EXPECT_FALSE(gate.CookieUsed(cookie, 1 * kS));
  gate.MarkCookieUsed(cookie, 1 * kS);
  EXPECT_TRUE(gate.CookieUsed(cookie, 1 * kS));
  EXPECT_TRUE(gate.CookieUsed(cookie, 10 * kS));   // within two lifetimes of the Connect
  EXPECT_FALSE(gate.CookieUsed(cookie, 12 * kS));  // by then it has expired anyway
  EXPECT_FALSE(gate.CookieUsed(gate.IssueCookie(client, 1 * kMs), 1 * kS));  // another one
}

TEST(HandshakeGateTest, ASealedHelloIsAnsweredOnceAndOnlyWhileItsClockIsFresh) {
  HandshakeGate gate(Sessions(), 30, 0);
  std::array<uint8_t, 24> nonce{};
  nonce[0] = 7;
  const uint64_t sent = 1'800'000'000'000;  // ms since 1970
  EXPECT_EQ(gate.AdmitSealedHello(sent, sent + 40, nonce, 0), std::nullopt);
  EXPECT_EQ(gate.AdmitSealedHello(sent, sent + 90, nonce, 50 * kMs), DropReason::kReplayed);
  // Replayed after 59 s, past what the cache remembers for it? Its clock says it is stale.
  EXPECT_EQ(gate.AdmitSealedHello(sent, sent + 59'000, nonce, 59 * kS),
            DropReason::kHandshakeStale);
  // Clocks apart by up to the window either way pass; beyond it they do not.
  nonce[0] = 8;
  EXPECT_EQ(gate.AdmitSealedHello(sent + 29'000, sent, nonce, 60 * kS), std::nullopt);
  nonce[0] = 9;
  EXPECT_EQ(gate.AdmitSealedHello(sent + 31'000, sent, nonce, 60 * kS),
            DropReason::kHandshakeStale);
  nonce[0] = 10;
  EXPECT_EQ(gate.AdmitSealedHello(sent - 31'000, sent, nonce, 60 * kS),
            DropReason::kHandshakeStale);
}

TEST(HandshakeGateTest, AnAnswerBeforeTheSessionIsSmallerThanWhatItAnswers) {
  EXPECT_TRUE(HandshakeGate::ReplySmallEnough(160, 256));
  EXPECT_FALSE(HandshakeGate::ReplySmallEnough(152, 152));  // the old 1.00 reflection
  EXPECT_FALSE(HandshakeGate::ReplySmallEnough(200, 192));
}

}  // namespace
}  // namespace hapfem::server
