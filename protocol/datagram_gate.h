#pragma once
// The first half of decoding a datagram (docs/PROTOCOL.md "Decoding"), in this order:
//   1. size gate: 12 bytes at least (size prefix, root offset, identifier), 1200 at most;
//   2. the marker: a sealed (authenticated) datagram starts with "HFSL", which no plain
//      datagram can (its first 4 bytes are a size below 1200, so bytes 2 and 3 are zero);
//   3. the size prefix must equal the datagram's length minus 4 (no truncation, no trailing
//      bytes), and bytes 8..11 must be the identifier "HAPF";
//   4. flatbuffers::Verifier with tight depth and table limits;
//   5. the protocol version, and a message type this code knows (the generated verifier
//      accepts unknown union types).
// The value checks of each message (finite numbers, unit quaternions, counts) come after.

#include <cstddef>
#include <cstdint>
#include <span>

#include "protocol/wire.h"

namespace hapfem::wire {

enum class GateError : uint8_t {
  kNone = 0,
  kTooShort,        // fewer bytes than any datagram has
  kTooLong,         // more than kMaxDatagramBytes
  kSealed,          // an authenticated datagram: needs the authenticated mode
  kSizeMismatch,    // size prefix does not match the length: truncated or trailing bytes
  kNotHapfem,       // wrong file identifier
  kMalformed,       // the FlatBuffers verifier refused it
  kVersion,         // protocol version this code does not speak
  kUnknownMessage,  // union type unknown to this version
};

/// Short, stable name of an error, for logs and drop counters ("too_short", ...).
const char* GateErrorName(GateError error);

/// First 4 bytes of a sealed datagram.
inline constexpr char kSealedMarker[] = "HFSL";
/// Verifier limits: the schema nests at most 4 tables deep (Datagram, Connect, Hello, ...).
inline constexpr unsigned kMaxDepth = 8;
inline constexpr unsigned kMaxTables = 32;

/// Runs steps 1-5. @returns the datagram (pointing into `bytes`) or null with *error set.
const Datagram* OpenDatagram(std::span<const uint8_t> bytes, GateError* error);

}  // namespace hapfem::wire
