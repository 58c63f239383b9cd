#include "protocol/control_channel.h"

#include <algorithm>
#include <cstring>

namespace hapfem::protocol {

bool ControlSender::Keep(std::span<const uint8_t> bytes, int64_t now_ns, int64_t timeout_ns) {
  if (window_full() || bytes.size() > wire::kMaxDatagramBytes) return false;
  for (Kept& k : kept_) {
    if (k.used) continue;
    k.used = true;
    k.sequence = next_++;
    k.transmissions = 1;
    k.timeout_ns = std::clamp(timeout_ns, kMinTimeoutNs, kMaxTimeoutNs);
    k.due_ns = now_ns + k.timeout_ns;
    k.size = static_cast<uint16_t>(bytes.size());
    std::memcpy(k.bytes.data(), bytes.data(), bytes.size());
    ++in_flight_;
    return true;
  }
  return false;
}

void ControlSender::Acknowledge(uint32_t ack) {
  for (Kept& k : kept_) {
    if (k.used && !SequenceNewer(k.sequence, ack)) {
      k.used = false;
      --in_flight_;
    }
  }
}

}  // namespace hapfem::protocol
