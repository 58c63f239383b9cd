#pragma once
// The daemon process's own figures, as Prometheus' conventional process_* metrics: CPU time,
// memory, descriptors, start time. Read from /proc/self on Linux when /metrics is scraped
// (network thread, a few tens of microseconds; never on the simulation thread).

#include <cstdint>
#include <optional>

namespace hapfem::server {

struct ProcessMetrics {
  double cpu_seconds = 0;  // user + system
  uint64_t resident_bytes = 0, virtual_bytes = 0;
  uint64_t open_fds = 0, max_fds = 0;
  double start_time_s = 0;  // since the Unix epoch
};

/// The figures now; nullopt where /proc cannot be read.
std::optional<ProcessMetrics> ReadProcessMetrics();

}  // namespace hapfem::server
