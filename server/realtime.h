#pragma once
// The optional real-time set-up of the simulation thread ([realtime] in the config): SCHED_FIFO
// priority, CPU pinning and mlockall. Each is applied when the process is permitted and
// otherwise reported as a warning; the loop measures its jitter either way. Called by the main
// thread on the simulation thread's handle before the loop starts its work.

#include <pthread.h>

#include <string>
#include <vector>

#include "server/daemon_config.h"

namespace hapfem::server {

struct RealtimeReport {
  std::vector<std::string> applied;   // what took effect, for an info line
  std::vector<std::string> warnings;  // what was asked for and refused, and why
};

RealtimeReport ApplyRealtime(const RealtimeSettings& settings, pthread_t simulation_thread);

}  // namespace hapfem::server
