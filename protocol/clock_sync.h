#pragma once
// Round-trip time and clock offset from the envelope's echo fields (NTP's four timestamps on
// every datagram, docs/PROTOCOL.md "Time"). Both sides use it: the client to map server times
// into its own clock, the server to watch each session's latency.
//
// For a datagram received at local time t4 that echoes our datagram sent at t1 (local clock),
// which the peer received at t2 and answered at t3 = its send_time_ns (peer clock) after
// holding it echo_hold_ns = t3 - t2:
//   round trip  = (t4 - t1) - (t3 - t2)
//   offset      = ((t2 - t1) + (t3 - t4)) / 2      (peer clock minus local clock)
// The offset is exact when the two one-way delays are equal and off by half their difference
// otherwise. The estimate keeps the sample with the smallest round trip among the last few
// (NTP's clock filter: queueing only adds delay, so the fastest sample is the least skewed),
// and a smoothed round trip and its variation as TCP does (RFC 6298).

#include <array>
#include <chrono>
#include <cstdint>

#include "protocol/messages.h"

namespace hapfem::protocol {

/// The wall clock a Hello carries (Hello.sent_unix_ms; the sealed mode's freshness check): ms
/// since 1970-01-01 UTC.
inline uint64_t UnixNowMs() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

class ClockSync {
 public:
  static constexpr int kWindow = 8;

  /// Adds the echo of a received datagram; ignores envelopes that echo nothing yet or whose
  /// round trip comes out negative (clock steps, reordered echoes). @returns true if used.
  bool Add(const Envelope& received, int64_t local_receive_time_ns);

  bool valid() const { return samples_ > 0; }
  /// Smoothed round trip, ns (RFC 6298 SRTT).
  int64_t smoothed_rtt_ns() const { return srtt_ns_; }
  /// Mean deviation of the round trip, ns (RFC 6298 RTTVAR).
  int64_t rtt_variation_ns() const { return rttvar_ns_; }
  /// Smallest round trip in the window, ns.
  int64_t min_rtt_ns() const;
  /// Peer clock minus local clock, ns, from the window's fastest sample.
  int64_t offset_ns() const;
  /// A peer time in the local clock.
  int64_t ToLocal(int64_t peer_time_ns) const { return peer_time_ns - offset_ns(); }

 private:
  struct Sample {
    int64_t rtt_ns;
    int64_t offset_ns;
  };
  std::array<Sample, kWindow> window_{};
  int samples_ = 0;  // total added
  int64_t srtt_ns_ = 0, rttvar_ns_ = 0;
};

}  // namespace hapfem::protocol
