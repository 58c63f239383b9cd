#include "server/process_metrics.h"

#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace hapfem::server {

std::optional<ProcessMetrics> ReadProcessMetrics() {
  // /proc/self/stat: "pid (comm) state ..." with comm in parentheses (it may hold spaces);
  // the fields after it are numbered from 3 (proc(5)).
  std::ifstream stat_file("/proc/self/stat");
  std::string stat((std::istreambuf_iterator<char>(stat_file)), std::istreambuf_iterator<char>());
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream rest(stat.substr(close + 2));
  std::vector<std::string> field(3);  // field[3] is the state
  for (std::string f; rest >> f;) field.push_back(f);
  if (field.size() <= 24) return std::nullopt;

  const double ticks_per_s = static_cast<double>(sysconf(_SC_CLK_TCK));
  const uint64_t page_bytes = static_cast<uint64_t>(sysconf(_SC_PAGESIZE));
  ProcessMetrics m;
  m.cpu_seconds = (std::stod(field[14]) + std::stod(field[15])) / ticks_per_s;  // utime, stime
  m.virtual_bytes = std::stoull(field[23]);
  m.resident_bytes = std::stoull(field[24]) * page_bytes;

  // The start time is in ticks since boot; the boot time is /proc/stat's btime.
  std::ifstream boot("/proc/stat");
  for (std::string key; boot >> key;) {
    if (key == "btime") {
      double btime_s = 0;
      boot >> btime_s;
      m.start_time_s = btime_s + std::stod(field[22]) / ticks_per_s;
      break;
    }
  }
  std::error_code error;
  for (auto it = std::filesystem::directory_iterator("/proc/self/fd", error);
       !error && it != std::filesystem::directory_iterator(); it.increment(error))
    ++m.open_fds;
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) == 0) m.max_fds = limit.rlim_cur;
  return m;
}

}  // namespace hapfem::server
