#include "server/net_counters.h"

#include "protocol/datagram_gate.h"

namespace hapfem::server {

DropReason DropReasonOf(wire::GateError error) {
  switch (error) {
    case wire::GateError::kSealed:
      return DropReason::kSealed;
    case wire::GateError::kTooShort:
      return DropReason::kTooShort;
    case wire::GateError::kTooLong:
      return DropReason::kTooLong;
    case wire::GateError::kSizeMismatch:
      return DropReason::kSizeMismatch;
    case wire::GateError::kNotHapfem:
      return DropReason::kNotHapfem;
    case wire::GateError::kMalformed:
      return DropReason::kMalformed;
    case wire::GateError::kVersion:
      return DropReason::kVersion;
    case wire::GateError::kUnknownMessage:
      return DropReason::kUnknownMessage;
    case wire::GateError::kNone:
      break;
  }
  return DropReason::kBadValue;  // the gate passed: a value check failed
}

const char* DropReasonName(DropReason reason) {
  // The gate's reasons keep the gate's names.
  for (wire::GateError e :
       {wire::GateError::kSealed, wire::GateError::kTooShort, wire::GateError::kTooLong,
        wire::GateError::kSizeMismatch, wire::GateError::kNotHapfem, wire::GateError::kMalformed,
        wire::GateError::kVersion, wire::GateError::kUnknownMessage}) {
    if (DropReasonOf(e) == reason) return wire::GateErrorName(e);
  }
  static const char* const kAfterGate[] = {"bad_value",         "rate_limited", "hello_too_small",
                                           "handshake_limited", "no_session",   "wrong_source",
                                           "closing",           "not_allowed",  "stale",
                                           "duplicate",         "out_of_order", "unexpected",
                                           "unauthenticated",   "replayed",     "handshake_stale"};
  const int i = static_cast<int>(reason) - static_cast<int>(DropReason::kBadValue);
  static_assert(sizeof kAfterGate / sizeof *kAfterGate ==
                static_cast<size_t>(DropReason::kCount) -
                    static_cast<size_t>(DropReason::kBadValue));
  return i >= 0 && i < static_cast<int>(sizeof kAfterGate / sizeof *kAfterGate) ? kAfterGate[i]
                                                                                : "?";
}

}  // namespace hapfem::server
