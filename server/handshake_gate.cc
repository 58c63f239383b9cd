#include "server/handshake_gate.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace hapfem::server {
namespace {

int64_t Ms(int64_t ns) { return ns / 1'000'000; }

}  // namespace

HandshakeGate::HandshakeGate(const SessionSettings& sessions, double hello_freshness_s,
                             int64_t now_ns)
    : cookies_(sessions.cookie_lifetime_ms, Ms(now_ns)),
      source_limiter_(sessions.source_handshakes_per_s,
                      std::max(2.0, 2 * sessions.source_handshakes_per_s)),
      // About max_pending_handshakes challenges per cookie lifetime, at most.
      total_limiter_(sessions.max_pending_handshakes * 1000.0 / sessions.cookie_lifetime_ms,
                     sessions.max_pending_handshakes),
      hello_freshness_ms_(1e3 * hello_freshness_s),
      // Cookies are issued at most max_pending_handshakes per lifetime and remembered for two:
      // twice that many, in 4-way buckets at half load at most. (The sealed Hellos' table:
      // ReplayCache's default size; a full bucket drops the Hello, whose sender tries again.)
      cookies_used_(std::bit_ceil(static_cast<size_t>(sessions.max_pending_handshakes))) {}

std::optional<DropReason> HandshakeGate::AdmitSealedHello(uint64_t sent_unix_ms,
                                                          uint64_t unix_now_ms,
                                                          std::span<const uint8_t> nonce,
                                                          int64_t now_ns) {
  if (!(std::abs(static_cast<double>(unix_now_ms) - static_cast<double>(sent_unix_ms)) <=
        hello_freshness_ms_)) {
    return DropReason::kHandshakeStale;
  }
  // Remembered for as long as its clock could still pass: twice the window.
  const auto remember_ns = static_cast<int64_t>(2e6 * hello_freshness_ms_);
  switch (hellos_seen_.Insert(nonce, now_ns, now_ns + remember_ns)) {
    case ReplayCache::Seen::kNew:
      return std::nullopt;
    case ReplayCache::Seen::kSeen:
      return DropReason::kReplayed;
    case ReplayCache::Seen::kNoRoom:
      break;
  }
  return DropReason::kHandshakeLimited;  // the client sends another Hello, another nonce
}

bool HandshakeGate::TakeReplyBudget(const asio::ip::udp::endpoint& to, int64_t now_ns) {
  return source_limiter_.Allow(to, now_ns) && total_limiter_.TryTake(now_ns);
}

Cookie HandshakeGate::IssueCookie(const asio::ip::udp::endpoint& to, int64_t now_ns) {
  return cookies_.Make(to, Ms(now_ns));
}

CookieJar::Verdict HandshakeGate::CheckCookie(const Cookie& cookie,
                                              const asio::ip::udp::endpoint& from, int64_t now_ns) {
  return cookies_.Check(cookie, from, Ms(now_ns));
}

bool HandshakeGate::CookieUsed(const Cookie& cookie, int64_t now_ns) const {
  return cookies_used_.Contains(CookieMac(cookie), now_ns);  // the MAC: random, the cache's key
}

void HandshakeGate::MarkCookieUsed(const Cookie& cookie, int64_t now_ns) {
  cookies_used_.Insert(CookieMac(cookie), now_ns, now_ns + 2 * cookies_.lifetime_ms() * 1'000'000);
}

}  // namespace hapfem::server
