// Issue 19's HTTP attacks (docs/RELIABILITY.md "HTTP"), against the real hapfemd on 127.0.0.1:
// HTTP runs on a thread of its own, /metrics is rendered at most every 100 ms however many are
// asked for, and at the descriptor limit the acceptor backs off instead of spinning.
// - 400 idle TCP connections to the HTTP port of a daemon started with RLIMIT_NOFILE 256;
// - /metrics asked for by 8 clients at once, each as fast as it is answered;
// each beside a haptic session sending 2,000 poses at 1 kHz: the poses keep flowing, and the
// daemon's CPU (from /proc) is not spent spinning. Bounded: a few seconds each.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "paced_poses.h"
#include "server/http_server.h"
#include "udp_test_client.h"

namespace hapfem::reliability {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::UdpTestClient;

// CPU seconds (user + system) the process has used, from /proc/<pid>/stat.
double CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), {});
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));
  std::string field;
  long long utime = 0, stime = 0;
  for (int i = 3; fields >> field; ++i) {  // field 3 is the state
    if (i == 14) utime = std::stoll(field);
    if (i == 15) {
      stime = std::stoll(field);
      break;
    }
  }
  return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// A metric of the daemon, asked again (for up to 5 s) while the page is refused (503) or
// does not come: the tests' own reads compete with the floods.
double Metric(const DaemonProcess& daemon, const std::string& name) {
  for (int i = 0; i < 50; ++i) {
    const std::string page = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics", 1000);
    if (page.rfind("HTTP/1.0 200", 0) == 0) return client::MetricValue(page, name);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return std::nan("");
}

// Sends 2,000 poses pressing the beam at 1 kHz; @returns the daemon's CPU over them, in cores.
double Press2000(const DaemonProcess& daemon, UdpTestClient* haptic) {
  const double cpu_before = CpuSeconds(daemon.pid());
  const auto start = std::chrono::steady_clock::now();
  PacedPoses poses(haptic);
  poses.Hold(2000, Press());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return (CpuSeconds(daemon.pid()) - cpu_before) / seconds;
}

const std::string kPoses = client::ProbeMetric("hapfem_probe_poses_total", 0);

class IdleConnectionsTest : public ::testing::TestWithParam<int> {};

// At RLIMIT_NOFILE 256 the connection cap (64) holds before the descriptors run out; at 40 the
// descriptors run out first, and the acceptor's back-off is what keeps it from spinning.
TEST_P(IdleConnectionsTest, AtTheDescriptorLimitCostNoSpinAndNoPoses) {
  const rlim_t limit = static_cast<rlim_t>(GetParam());
  // The daemon gets the limit (the test keeps its own for its 400 sockets).
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &saved), 0);
  ASSERT_GE(saved.rlim_max, 1024u);
  rlimit low = saved;
  low.rlim_cur = limit;
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &low), 0);
  DaemonProcess daemon(DaemonConfigText(""));
  rlimit high = saved;
  high.rlim_cur = std::max<rlim_t>(saved.rlim_cur, 1024);
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &high), 0);
  ASSERT_TRUE(daemon.running());

  UdpTestClient haptic(daemon.udp_port());
  ASSERT_TRUE(
      server::testing::Welcomed(haptic.Handshake(haptic.MakeHello(wire::Role::Haptic, {}))));
  const double quiet_cores = Press2000(daemon, &haptic);
  const double applied_quiet = Metric(daemon, kPoses);
  std::vector<int> idle;
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(daemon.http_port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  for (int i = 0; i < 400; ++i) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(fd, 0);
    if (connect(fd, reinterpret_cast<const sockaddr*>(&to), sizeof to) != 0) {
      close(fd);
      continue;
    }
    idle.push_back(fd);  // never sends a request
  }
  const double flooded_cores = Press2000(daemon, &haptic);
  for (int fd : idle) close(fd);
  const double applied = Metric(daemon, kPoses) - applied_quiet;
  std::printf(
      "RLIMIT_NOFILE %d, %zu idle HTTP connections: daemon CPU %.2f cores (%.2f without); "
      "poses applied %.0f of 2000\n",
      static_cast<int>(limit), idle.size(), flooded_cores, quiet_cores, applied);
  EXPECT_EQ(idle.size(), 400u);
  // A spinning acceptor takes a whole core (0.96 measured before the back-off).
  EXPECT_LT(flooded_cores - quiet_cores, 0.4);
  EXPECT_GE(applied, 0.99 * 2000);
}

INSTANTIATE_TEST_SUITE_P(Limits, IdleConnectionsTest, ::testing::Values(256, 40));

TEST(HttpFloodTest, AMetricsFloodIsRenderedAtMostTenTimesASecond) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient haptic(daemon.udp_port());
  ASSERT_TRUE(
      server::testing::Welcomed(haptic.Handshake(haptic.MakeHello(wire::Role::Haptic, {}))));
  std::atomic<bool> stop{false};
  std::mutex seen;
  int answers = 0, pages = 0;
  std::set<std::string> renderings;
  std::vector<std::thread> flood;
  for (int t = 0; t < 8; ++t) {  // 8 clients at once, each as fast as it is answered
    flood.emplace_back([&] {
      for (int i = 0; i < 5'000 && !stop; ++i) {  // bounded: at most 5,000 requests each
        const std::string page = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics", 1000);
        std::lock_guard<std::mutex> lock(seen);
        ++answers;
        if (page.rfind("HTTP/1.0 200", 0) != 0) continue;
        ++pages;
        renderings.insert(page);
      }
    });
  }
  const auto start = std::chrono::steady_clock::now();
  const double cores = Press2000(daemon, &haptic);
  stop = true;
  for (std::thread& t : flood) t.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double applied = Metric(daemon, kPoses);
  std::printf(
      "/metrics flood: %d requests in %.2f s (%.0f / s), %d pages (the rest 503), %zu distinct "
      "renderings (%.1f / s); poses applied %.0f of 2000; daemon CPU %.2f cores\n",
      answers, seconds, answers / seconds, pages, renderings.size(), renderings.size() / seconds,
      applied, cores);
  EXPECT_GE(applied, 0.99 * 2000);
  // One rendering per 100 ms at most (and the first), whatever the request rate.
  EXPECT_LE(renderings.size(), 10 * seconds + 2);
  EXPECT_LE(pages, server::HttpServer::kMaxRequestsPerS * seconds +
                       server::HttpServer::kMaxRequestsPerS / 2 + 1);
}

}  // namespace
}  // namespace hapfem::reliability
