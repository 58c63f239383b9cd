#include "server/realtime.h"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace hapfem::server {

RealtimeReport ApplyRealtime(const RealtimeSettings& settings, pthread_t thread) {
  RealtimeReport report;
  if (settings.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      report.applied.push_back("memory locked (mlockall)");
    } else {
      report.warnings.push_back(std::string("realtime.lock_memory: mlockall failed: ") +
                                std::strerror(errno) +
                                " (raise LimitMEMLOCK or grant CAP_IPC_LOCK)");
    }
  }
  if (settings.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(settings.cpu, &set);
    const int error = pthread_setaffinity_np(thread, sizeof set, &set);
    if (error == 0) {
      report.applied.push_back("simulation thread pinned to CPU " + std::to_string(settings.cpu));
    } else {
      report.warnings.push_back("realtime.cpu = " + std::to_string(settings.cpu) +
                                ": cannot pin: " + std::strerror(error));
    }
  }
  if (settings.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = settings.fifo_priority;
    const int error = pthread_setschedparam(thread, SCHED_FIFO, &param);
    if (error == 0) {
      report.applied.push_back("simulation thread SCHED_FIFO priority " +
                               std::to_string(settings.fifo_priority));
    } else {
      report.warnings.push_back(
          "realtime.fifo_priority = " + std::to_string(settings.fifo_priority) + ": " +
          std::strerror(error) + " (needs CAP_SYS_NICE or LimitRTPRIO); running SCHED_OTHER");
    }
  }
  return report;
}

}  // namespace hapfem::server
