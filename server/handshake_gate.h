#pragma once
// What the handshake must pass before a session exists (docs/PROTOCOL.md section 5,
// docs/RELIABILITY.md "Budgets"): the stateless cookies a Challenge carries and a Connect brings
// back (each opens one session), the budget of replies to addresses that have not proven they
// receive there (each source address and port its share, then a total), the rule that such a
// reply is smaller than what it answers, and in the sealed mode the freshness and uniqueness of
// each Hello. It decides; SessionManager composes and sends. Network thread only; times are the
// caller's (simulated in the tests); no allocation after construction.

#include <cstdint>
#include <optional>
#include <span>

#include <asio/ip/udp.hpp>

#include "server/cookie_jar.h"
#include "server/daemon_config.h"
#include "server/net_counters.h"
#include "server/rate_limiter.h"
#include "server/replay_cache.h"

namespace hapfem::server {

class HandshakeGate {
 public:
  /// @param hello_freshness_s how far a sealed Hello's clock may be from ours.
  HandshakeGate(const SessionSettings& sessions, double hello_freshness_s, int64_t now_ns);

  /// A sealed Hello sent at `sent_unix_ms` by its clock, with `nonce` (at least 16 bytes),
  /// arriving at `unix_now_ms` by ours: answered once, and only while fresh. @returns why it
  /// is dropped, or nothing.
  std::optional<DropReason> AdmitSealedHello(uint64_t sent_unix_ms, uint64_t unix_now_ms,
                                             std::span<const uint8_t> nonce, int64_t now_ns);
  /// Spends a reply to `to` before its session (a Challenge or a Reject): its address and
  /// port's share first, so that a flood from some cannot take every answer from the others,
  /// then the total. @returns false if there is none left (nothing is sent).
  bool TakeReplyBudget(const asio::ip::udp::endpoint& to, int64_t now_ns);
  /// The no-larger-reply rule: an answer to an address not yet validated is sent only if it is
  /// smaller than the datagram it answers (both as they travel).
  static bool ReplySmallEnough(size_t reply_bytes, size_t request_bytes) {
    return reply_bytes < request_bytes;
  }

  /// A cookie for a Challenge to `to`.
  Cookie IssueCookie(const asio::ip::udp::endpoint& to, int64_t now_ns);
  int64_t cookie_lifetime_ms() const { return cookies_.lifetime_ms(); }
  /// Whether a Connect's cookie was made for `from` by this server within its lifetime.
  CookieJar::Verdict CheckCookie(const Cookie& cookie, const asio::ip::udp::endpoint& from,
                                 int64_t now_ns);
  /// Whether a session was opened with `cookie` (until it could no longer be valid).
  bool CookieUsed(const Cookie& cookie, int64_t now_ns) const;
  /// A session opened with `cookie`: a Connect replayed after it left opens nothing.
  void MarkCookieUsed(const Cookie& cookie, int64_t now_ns);

 private:
  CookieJar cookies_;
  SourceRateLimiter source_limiter_;  // replies per source address and port
  TokenBucket total_limiter_;         // replies in all
  double hello_freshness_ms_;
  ReplayCache hellos_seen_;   // the nonces of sealed Hellos answered within the window
  ReplayCache cookies_used_;  // the cookies sessions were opened with, until they expire
};

}  // namespace hapfem::server
