#include "protocol/datagram_gate.h"

#include <cstring>

namespace hapfem::wire {

const char* GateErrorName(GateError error) {
  switch (error) {
    case GateError::kNone:
      return "none";
    case GateError::kTooShort:
      return "too_short";
    case GateError::kTooLong:
      return "too_long";
    case GateError::kSealed:
      return "sealed";
    case GateError::kSizeMismatch:
      return "size_mismatch";
    case GateError::kNotHapfem:
      return "not_hapfem";
    case GateError::kMalformed:
      return "malformed";
    case GateError::kVersion:
      return "version";
    case GateError::kUnknownMessage:
      return "unknown_message";
  }
  return "unknown_error";
}

const Datagram* OpenDatagram(std::span<const uint8_t> bytes, GateError* error) {
  constexpr size_t kHeaderBytes = 12;  // size prefix, root offset, identifier
  const auto fail = [error](GateError e) -> const Datagram* {
    *error = e;
    return nullptr;
  };
  if (bytes.size() >= 4 && std::memcmp(bytes.data(), kSealedMarker, 4) == 0)
    return fail(GateError::kSealed);
  if (bytes.size() < kHeaderBytes) return fail(GateError::kTooShort);
  if (bytes.size() > kMaxDatagramBytes) return fail(GateError::kTooLong);
  const uint32_t prefix = flatbuffers::ReadScalar<uint32_t>(bytes.data());
  if (prefix != bytes.size() - sizeof(uint32_t)) return fail(GateError::kSizeMismatch);
  if (std::memcmp(bytes.data() + 8, kFileIdentifier, 4) != 0) return fail(GateError::kNotHapfem);
  flatbuffers::Verifier verifier(bytes.data(), bytes.size(), kMaxDepth, kMaxTables);
  if (!VerifySizePrefixedDatagramBuffer(verifier)) return fail(GateError::kMalformed);
  const Datagram* datagram = GetSizePrefixedDatagram(bytes.data());
  if (datagram->envelope()->version() != kProtocolVersion) return fail(GateError::kVersion);
  const auto type = static_cast<uint8_t>(datagram->message_type());
  if (type == 0 || type > static_cast<uint8_t>(Message::MAX))
    return fail(GateError::kUnknownMessage);
  *error = GateError::kNone;
  return datagram;
}

}  // namespace hapfem::wire
