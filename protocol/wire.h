#pragma once
// The wire format's fixed facts (docs/PROTOCOL.md) and the code flatc generates from
// protocol/hapfem.fbs (namespace hapfem::wire).

#include <cstddef>
#include <cstdint>

#include "protocol/hapfem_generated.h"

namespace hapfem::wire {

/// Protocol version this code speaks (Envelope.version).
inline constexpr uint16_t kProtocolVersion = 1;
/// No datagram is larger: no IP fragmentation on any path (IPv6 minimum MTU 1280 less headers).
inline constexpr size_t kMaxDatagramBytes = 1200;
/// Bytes 8..11 of every plain datagram: a datagram is a size-prefixed FlatBuffer (4-byte
/// little-endian size of the rest, then the root offset, then this identifier).
inline constexpr char kFileIdentifier[] = "HAPF";
/// Channels (Channel::MIN .. Channel::MAX): per-channel state is an array of this many.
inline constexpr size_t kChannelCount = static_cast<size_t>(Channel::MAX) + 1;
/// A Hello is at least this large (padded), including the size prefix: an unvalidated address
/// never gets more bytes than it sent (docs/PROTOCOL.md section 4).
inline constexpr size_t kMinHelloBytes = 256;
/// Goodbye is unreliable: sent this many times, this far apart (docs/PROTOCOL.md section 4).
inline constexpr int kGoodbyeCount = 3;
inline constexpr int64_t kGoodbyeSpacingNs = 10'000'000;
/// A positive stream rate below this is granted at this rate, Hz (docs/PROTOCOL.md section 5):
/// one every 100 s.
inline constexpr float kSlowestStreamHz = 0.01f;

}  // namespace hapfem::wire
