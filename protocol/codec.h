#pragma once
// Datagram codec: bytes <-> protocol::Datagram (docs/PROTOCOL.md "Decoding").
// Decode = the gate (datagram_gate.h) -> value checks (finite numbers, unit quaternions, enum
// values and counts within limits, consistent chunk fields) -> plain structs. Neither direction
// allocates after the first use.

#include <cstdint>
#include <span>

#include "protocol/datagram_gate.h"
#include "protocol/messages.h"

namespace hapfem::protocol {

struct DecodeResult {
  wire::GateError gate = wire::GateError::kNone;
  // Non-null when the datagram opened but a value is bad: the field, e.g. "probe_pose.pose".
  const char* bad_field = nullptr;
  bool envelope_read = false;  // the envelope's fields were read (also when a value is bad)
  bool ok() const { return gate == wire::GateError::kNone && bad_field == nullptr; }
  /// "size_mismatch", "bad_value", ... for drop counters.
  const char* reason() const;
};

/// Decodes a datagram into *out (overwritten; its message alternative is replaced).
DecodeResult Decode(std::span<const uint8_t> bytes, Datagram* out);

/// A unit quaternion's or direction's length may differ from 1 by this much (float round-off
/// of poses composed on the client).
inline constexpr float kUnitLengthTolerance = 1e-3f;
/// A ProbePose's bounds, per component (docs/PROTOCOL.md section 2): far beyond any device's
/// workspace and any hand's speed, far inside float range. A pose past them is no device's; it
/// would throw the probe's proxy as far (and take it as many steps to come back).
inline constexpr float kMaxProbePositionM = 1e4f;
inline constexpr float kMaxProbeSpeedMPerS = 1e3f;
inline constexpr float kMaxProbeAngularSpeedRadPerS = 1e4f;

class Encoder {
 public:
  Encoder();
  /// Encodes a datagram; the bytes stay valid until the next call. Empty if the datagram would
  /// exceed wire::kMaxDatagramBytes (the chunkers keep every chunk inside it).
  std::span<const uint8_t> Encode(const Datagram& datagram);

 private:
  flatbuffers::FlatBufferBuilder builder_;
};

}  // namespace hapfem::protocol
