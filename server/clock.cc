#include "server/clock.h"

#include <cerrno>
#include <ctime>

namespace hapfem::server {

int64_t MonotonicNowNs() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

int64_t SteadyClock::NowNs() { return MonotonicNowNs(); }

void SteadyClock::SleepUntilNs(int64_t deadline_ns) {
  timespec t;
  t.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  t.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

}  // namespace hapfem::server
