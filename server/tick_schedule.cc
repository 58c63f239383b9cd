#include "server/tick_schedule.h"

#include <algorithm>

namespace hapfem::server {

TickSchedule::TickSchedule(int64_t start_ns, int64_t period_ns, int64_t late_threshold_ns)
    : start_ns_(start_ns), period_ns_(period_ns), late_threshold_ns_(late_threshold_ns) {}

int64_t TickSchedule::ExpectedTicks(int64_t now_ns) const {
  if (now_ns < start_ns_) return 0;
  return (now_ns - start_ns_) / period_ns_ + 1;
}

TickSchedule::Tick TickSchedule::Begin(int64_t now_ns) {
  const int64_t newest_due = std::max(next_tick_, ExpectedTicks(now_ns) - 1);
  Tick t;
  t.index = newest_due;
  t.missed = newest_due - next_tick_;
  t.lateness_ns = std::max<int64_t>(0, now_ns - (start_ns_ + newest_due * period_ns_));
  t.late = t.lateness_ns > late_threshold_ns_;
  ticks_missed_ += t.missed;
  ticks_late_ += t.late;
  ++ticks_run_;
  next_tick_ = newest_due + 1;
  return t;
}

}  // namespace hapfem::server
