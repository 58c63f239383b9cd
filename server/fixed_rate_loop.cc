#include "server/fixed_rate_loop.h"

namespace hapfem::server {

void RunFixedRateLoop(Clock* clock, const LoopSettings& settings, TickBody* body,
                      LoopMetrics* metrics, const std::atomic<bool>* stop) {
  TickSchedule schedule(clock->NowNs() + settings.period_ns, settings.period_ns,
                        settings.late_threshold_ns);
  while (!stop->load(std::memory_order_relaxed) && !body->finished()) {
    if (settings.max_ticks >= 0 &&
        schedule.ticks_run() + schedule.ticks_missed() >= settings.max_ticks) {
      break;
    }
    clock->SleepUntilNs(schedule.next_deadline_ns());
    const int64_t start_ns = clock->NowNs();
    const TickSchedule::Tick tick = schedule.Begin(start_ns);
    // How late the wake-up was against the first deadline it missed: with skipped ticks that
    // is more than a period.
    metrics->period_error.Record(tick.lateness_ns + tick.missed * settings.period_ns);
    body->RunTick(tick, start_ns);
    metrics->step_time.Record(clock->NowNs() - start_ns);
    metrics->ticks_run.store(schedule.ticks_run(), std::memory_order_relaxed);
    metrics->ticks_missed.store(schedule.ticks_missed(), std::memory_order_relaxed);
    metrics->ticks_late.store(schedule.ticks_late(), std::memory_order_relaxed);
  }
}

}  // namespace hapfem::server
