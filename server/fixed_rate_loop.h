#pragma once
// The simulation thread's loop: sleep to the next absolute deadline, start the tick that is
// due (skipping, not catching up, the ones that are too late: TickSchedule), run it, and
// measure its period error and step time. docs/OPERATIONS.md "The loop".

#include <atomic>
#include <cstdint>

#include "server/clock.h"
#include "server/sim_types.h"
#include "server/tick_schedule.h"

namespace hapfem::server {

/// What runs in every tick.
class TickBody {
 public:
  virtual ~TickBody() = default;
  /// Runs one tick that started at start_ns. Simulation thread; must be realtime-safe.
  virtual void RunTick(const TickSchedule::Tick& tick, int64_t start_ns) noexcept = 0;
  /// True when the loop should end (after a shutdown ramp, or a finished replay).
  virtual bool finished() const = 0;
};

struct LoopSettings {
  int64_t period_ns = 1'000'000;
  int64_t late_threshold_ns = 250'000;
  int64_t max_ticks = -1;  // stop after this many ticks run or missed; -1: no limit
};

/// Runs ticks until `stop` is set, the body is finished or max_ticks are done; the counters in
/// *metrics are updated every tick (ticks_run + ticks_missed = ticks due so far). Simulation
/// thread; realtime-safe if the body is.
void RunFixedRateLoop(Clock* clock, const LoopSettings& settings, TickBody* body,
                      LoopMetrics* metrics, const std::atomic<bool>* stop);

}  // namespace hapfem::server
