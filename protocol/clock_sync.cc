#include "protocol/clock_sync.h"

#include <algorithm>
#include <cstdlib>

namespace hapfem::protocol {

namespace {

// The peer's times are whatever it sent: a sample is taken only if they could be clocks, which
// also keeps the arithmetic below from overflowing.
constexpr int64_t kMaxTimeNs = int64_t{1} << 62;   // 146 years of nanoseconds
constexpr int64_t kMaxEchoAgeNs = 60'000'000'000;  // our echoed time, and the peer's hold

}  // namespace

bool ClockSync::Add(const Envelope& e, int64_t t4) {
  if (e.echo_sequence == 0) return false;
  const int64_t t1 = e.echo_send_time_ns, t3 = e.send_time_ns, hold = e.echo_hold_ns;
  if (t4 < 0 || t4 > kMaxTimeNs || t1 < 0 || t1 > t4 || t4 - t1 > kMaxEchoAgeNs) return false;
  if (hold < 0 || hold > kMaxEchoAgeNs || t3 < -kMaxTimeNs || t3 > kMaxTimeNs) return false;
  const int64_t t2 = t3 - hold;
  const int64_t rtt = (t4 - t1) - hold;
  if (rtt < 0) return false;
  const int64_t offset = (t2 - t1) / 2 + (t3 - t4) / 2;
  window_[samples_ % kWindow] = {rtt, offset};
  if (samples_ == 0) {
    srtt_ns_ = rtt;
    rttvar_ns_ = rtt / 2;
  } else {
    rttvar_ns_ += (std::llabs(srtt_ns_ - rtt) - rttvar_ns_) / 4;
    srtt_ns_ += (rtt - srtt_ns_) / 8;
  }
  ++samples_;
  return true;
}

int64_t ClockSync::min_rtt_ns() const {
  const int n = std::min(samples_, kWindow);
  int64_t best = n > 0 ? window_[0].rtt_ns : 0;
  for (int i = 1; i < n; ++i) best = std::min(best, window_[i].rtt_ns);
  return best;
}

int64_t ClockSync::offset_ns() const {
  const int n = std::min(samples_, kWindow);
  int best = 0;
  for (int i = 1; i < n; ++i)
    if (window_[i].rtt_ns < window_[best].rtt_ns) best = i;
  return n > 0 ? window_[best].offset_ns : 0;
}

}  // namespace hapfem::protocol
