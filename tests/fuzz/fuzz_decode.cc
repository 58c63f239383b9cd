// libFuzzer target: the datagram decoder (docs/PROTOCOL.md section 7). Any bytes must decode or
// be refused without a crash, a sanitizer report or a leak; whatever decodes must encode again
// and decode to a datagram that encodes to the same bytes (the codec is its own inverse).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "protocol/codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hapfem::protocol;
  // The decoder reads FlatBuffers in place: give it an aligned copy, as a socket buffer is.
  std::vector<uint64_t> aligned((size + 7) / 8);
  std::copy(data, data + size, reinterpret_cast<uint8_t*>(aligned.data()));
  Datagram d;
  if (!Decode({reinterpret_cast<const uint8_t*>(aligned.data()), size}, &d).ok()) return 0;
  Encoder encoder;
  const std::span<const uint8_t> once = encoder.Encode(d);
  if (once.empty()) std::abort();  // decoded, so within every bound the encoder has
  std::vector<uint64_t> again((once.size() + 7) / 8);
  std::copy(once.begin(), once.end(), reinterpret_cast<uint8_t*>(again.data()));
  Datagram d2;
  if (!Decode({reinterpret_cast<const uint8_t*>(again.data()), once.size()}, &d2).ok())
    std::abort();
  Encoder encoder2;
  const std::span<const uint8_t> twice = encoder2.Encode(d2);
  if (!std::equal(once.begin(), once.end(), twice.begin(), twice.end())) std::abort();
  return 0;
}
