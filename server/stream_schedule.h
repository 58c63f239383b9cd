#pragma once
// When each of a session's timed streams is next due (docs/PROTOCOL.md section 6): proxy states,
// vertex frames and stats at their granted rates. A stream due at a service sends once and is
// next due one period after it was due; one that fell behind by more than a period (the
// network thread was late) is next due a period from now: a late thread never sends a burst
// of the ones it missed. Contact models are not timed: one goes with every tick to a session
// that holds a probe.
// Network thread only; no allocation (realtime-safe, though it is not on the 1 kHz path).

#include <array>
#include <cstdint>
#include <span>

#include "protocol/messages.h"

namespace hapfem::server {

/// Granted stream rates, Hz (0: not sent).
struct StreamGrants {
  float contact_models_hz = 0, proxy_states_hz = 0, vertex_frames_hz = 0, stats_hz = 0;
};

/// What a session of `role` asking for `wanted` is granted (docs/PROTOCOL.md section 5): a
/// haptic session a contact model every tick, a load test one if it asks; proxy states to
/// anyone, vertex frames to viewers and load tests, at most `display_hz`; stats at most 10 Hz.
/// A rate that is not positive and finite is not granted; a positive one below
/// wire::kSlowestStreamHz is granted at that rate.
StreamGrants GrantStreams(wire::Role role, std::span<const wire::StreamRate> wanted, float tick_hz,
                          float display_hz);

class StreamSchedule {
 public:
  /// The streams `grants` names, each due first at `now_ns`.
  void Start(const StreamGrants& grants, int64_t now_ns);
  /// New rates (a Subscribe); the due times stay.
  void Regrant(const StreamGrants& grants) { grants_ = grants; }
  const StreamGrants& grants() const { return grants_; }

  /// Whether `stream` is granted and due at `now_ns`; if so, it is next due a period after it
  /// was due, or a period after `now_ns` if that had passed. ContactModels: whether granted
  /// (every tick).
  bool TakeDue(wire::Stream stream, int64_t now_ns);

 private:
  float RateHz(wire::Stream stream) const;

  StreamGrants grants_;
  std::array<int64_t, 4> next_ns_{};  // by wire::Stream
};

}  // namespace hapfem::server
