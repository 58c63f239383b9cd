#pragma once
// The network side's ledger (docs/RELIABILITY.md): every datagram received is applied or
// counted under exactly one drop reason, so received = applied + sum of drops, exactly.
// Network thread writes; the metrics page reads on the same thread.

#include <array>
#include <cstdint>

#include "protocol/datagram_gate.h"

namespace hapfem::server {

enum class DropReason : uint8_t {
  // The decode gate (docs/PROTOCOL.md section 7), in its order.
  kSealed,
  kTooShort,
  kTooLong,
  kSizeMismatch,
  kNotHapfem,
  kMalformed,
  kVersion,
  kUnknownMessage,
  kBadValue,
  // After decoding.
  kRateLimited,       // the source's token bucket was empty
  kHelloTooSmall,     // a Hello below 256 bytes: answering it would amplify
  kHandshakeLimited,  // a Hello over its source's share, or over the total per cookie lifetime
  kNoSession,         // unknown session id, or a session message without one
  kWrongSource,       // a known session id from another address or port
  kClosing,           // the session is saying goodbye
  kNotAllowed,        // the role may not send this, or not on this channel
  kStale,             // a probe pose older than the newest applied
  kDuplicate,         // a Control sequence already processed
  kOutOfOrder,        // a Control sequence ahead of the next one (the sender repeats it)
  kUnexpected,        // a message a server never receives (Challenge, Welcome, ...)
  // The sealed mode (security.key_file).
  kUnauthenticated,  // not sealed, or it does not open with the key (a stranger, a corruption)
  kReplayed,         // a session counter seen before, or older than the replay window; a
                     // sealed Hello or a Connect's cookie answered before
  kHandshakeStale,   // a sealed Hello whose clock is outside security.hello_freshness_s
  kCount
};

/// "sealed", "too_short", ... (the /metrics label and docs/OPERATIONS.md).
const char* DropReasonName(DropReason reason);
/// The drop reason of a decode failure (kBadValue when the gate passed).
DropReason DropReasonOf(wire::GateError error);

struct NetCounters {
  uint64_t received = 0, applied = 0;
  std::array<uint64_t, static_cast<size_t>(DropReason::kCount)> dropped{};
  uint64_t bytes_in = 0, bytes_out = 0, sent = 0;
  uint64_t send_failures = 0;  // the socket refused a datagram (buffer full)
  // Anti-amplification: bytes from and to addresses that have not returned a cookie.
  uint64_t unvalidated_bytes_in = 0, unvalidated_bytes_out = 0;
  uint64_t replies_withheld = 0;  // an answer to an unvalidated address larger than its request
  uint64_t challenges = 0, sessions_opened = 0, sessions_timed_out = 0, rejects = 0;
  uint64_t probes_idle = 0;         // sessions dropped for holding a probe without poses
  uint64_t frames_over_budget = 0;  // vertex frames not sent: the session's byte budget was spent
  uint64_t retransmissions = 0;
  // Commands refused before they were carried out (docs/OPERATIONS.md "Authority").
  uint64_t commands_not_allowed = 0, commands_rate_limited = 0;
  // Errors sent to sessions for refused datagrams, and those over the budget (one per code per
  // 2 s per session) not sent.
  uint64_t errors_sent = 0, errors_withheld = 0;

  uint64_t total_dropped() const {
    uint64_t sum = 0;
    for (uint64_t d : dropped) sum += d;
    return sum;
  }
};

}  // namespace hapfem::server
