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

}  // namespace hapfem::wire
