#pragma once
// The simulation thread's clock, injectable so that the loop's logic (overruns, skips, the
// force guard) is tested on simulated time. The real one is CLOCK_MONOTONIC, the clock of
// std::chrono::steady_clock on Linux, which the network thread stamps arrivals with.

#include <cstdint>

namespace hapfem::server {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Monotonic time, ns. Realtime-safe.
  virtual int64_t NowNs() = 0;
  /// Sleeps until the absolute time (returns at once if it has passed). Realtime-safe.
  virtual void SleepUntilNs(int64_t deadline_ns) = 0;
};

/// CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME): no drift from sleep overshoot.
class SteadyClock final : public Clock {
 public:
  int64_t NowNs() override;
  void SleepUntilNs(int64_t deadline_ns) override;
};

/// Monotonic time now, ns (the same clock as SteadyClock), for any thread.
int64_t MonotonicNowNs();

}  // namespace hapfem::server
