#pragma once
// The fixed-rate schedule of the simulation thread: tick k is due at start + k * period
// (absolute deadlines, so sleep overshoot never accumulates). A tick that cannot start before
// the next one is due is missed: skipped, not caught up. At every moment
//   ticks_run + ticks_missed = ticks expected from wall time (those due so far),
// which the metrics and the tests reconcile exactly. Pure logic: the clock is the caller's.

#include <cstdint>

namespace hapfem::server {

class TickSchedule {
 public:
  /// @param period_ns > 0. @param late_threshold_ns a run tick that starts more than this after
  ///        its deadline is counted late (an overrun of the previous tick or a late wake-up).
  TickSchedule(int64_t start_ns, int64_t period_ns, int64_t late_threshold_ns);

  /// When the next tick is due; the loop sleeps until then.
  int64_t next_deadline_ns() const { return start_ns_ + next_tick_ * period_ns_; }

  struct Tick {
    int64_t index;        // tick number, from 0
    int64_t missed;       // ticks skipped just before this one
    int64_t lateness_ns;  // start time minus deadline, >= 0
    bool late;
  };
  /// Starts the tick due at or before now: the newest one whose deadline has passed, counting
  /// the ones in between as missed. Call only when now >= next_deadline_ns().
  Tick Begin(int64_t now_ns);

  int64_t ticks_run() const { return ticks_run_; }
  int64_t ticks_missed() const { return ticks_missed_; }
  int64_t ticks_late() const { return ticks_late_; }
  /// Ticks whose deadline is at or before now.
  int64_t ExpectedTicks(int64_t now_ns) const;

 private:
  int64_t start_ns_, period_ns_, late_threshold_ns_;
  int64_t next_tick_ = 0;
  int64_t ticks_run_ = 0, ticks_missed_ = 0, ticks_late_ = 0;
};

}  // namespace hapfem::server
