// A daemon whose stderr nobody reads (docs/RELIABILITY.md, "An unread log"): the test starts
// the real hapfemd on 127.0.0.1 with its stderr a pipe, reads it only until the ports are
// known, then opens session after session (each logs a line or two) until the pipe and the
// logging queue are full and lines are dropped. The network thread must not wait on the pipe:
// handshakes keep being answered, /metrics counts the dropped lines, and a haptic session
// still feels the beam. Once the log is read again the daemon stops cleanly and its last line
// reports the lines it dropped. Bounded in count and time.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "paced_poses.h"

namespace hapfem::reliability {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::UdpTestClient;
using server::testing::Welcomed;

constexpr int kMaxSessions = 10000;  // a 64 kB pipe fills in some 350 at this pace (measured)
constexpr auto kMaxTime = std::chrono::seconds(60);
constexpr size_t kPageBytes = 4096;  // a pipe fills page by page: full with less than one free
// The sessions' pace, under the config's source_handshakes_per_s (1,000, its largest): the
// source's bucket (2,000) would run dry after a few thousand handshakes at full speed.
constexpr auto kSessionInterval = std::chrono::microseconds(1250);

double Dropped(const DaemonProcess& daemon) {
  return client::MetricValue(client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics"),
                             "hapfem_log_lines_dropped_total");
}

// Observers, one after the other, each from a port of its own: it connects and says goodbye,
// two log lines. (All from 127.0.0.1: the test's config lifts the source's quotas, and the
// sessions are paced under them.) @returns how many were welcomed (of `count`; stops at the
// first that is not).
int OpenAndCloseSessions(const DaemonProcess& daemon, int count) {
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < count; ++i, next += kSessionInterval) {
    std::this_thread::sleep_until(next);
    UdpTestClient observer(daemon.udp_port());
    if (!Welcomed(observer.Handshake(observer.MakeHello(wire::Role::Observer, {}), 1000))) return i;
    observer.Send(wire::Channel::Control, protocol::Goodbye{});
  }
  return count;
}

TEST(UnreadLogTest, AStderrNobodyReadsCostsLogLinesNotSessions) {
  DaemonProcess daemon(
      DaemonConfigText("[logging]\nqueue_lines = 16\n"
                       "[sessions]\nsource_handshakes_per_s = 1000\nsource_packets_per_s = 100000\n"
                       "max_pending_handshakes = 65536\n"));
  ASSERT_TRUE(daemon.running());
  const size_t log_read = daemon.ReadLog().size();
  const size_t capacity = daemon.LogPipeCapacity();
  ASSERT_GT(capacity, kPageBytes);

  // Until the pipe is full and lines are being dropped.
  int sessions = 0;
  const auto deadline = std::chrono::steady_clock::now() + kMaxTime;
  while (sessions < kMaxSessions && std::chrono::steady_clock::now() < deadline &&
         (daemon.UnreadLogBytes() + kPageBytes < capacity || Dropped(daemon) == 0)) {
    const int welcomed = OpenAndCloseSessions(daemon, 50);
    sessions += welcomed;
    ASSERT_EQ(welcomed, 50) << "after " << sessions << " sessions";
  }
  const size_t unread = daemon.UnreadLogBytes();
  ASSERT_GT(unread + kPageBytes, capacity) << "the pipe never filled";
  const double dropped_full = Dropped(daemon);
  ASSERT_GT(dropped_full, 0);
  // With the pipe full: 100 sessions more, every one welcomed; the pipe stays full and more
  // lines are dropped.
  EXPECT_EQ(OpenAndCloseSessions(daemon, 100), 100);
  sessions += 100;
  EXPECT_GT(daemon.UnreadLogBytes() + kPageBytes, capacity);
  const double dropped_more = Dropped(daemon);
  EXPECT_GT(dropped_more, dropped_full);

  // With the log still unread: a haptic session gets in and feels the beam.
  UdpTestClient haptic(daemon.udp_port(), 2);
  ASSERT_TRUE(Welcomed(haptic.Handshake(haptic.MakeHello(wire::Role::Haptic, {}))));
  PacedPoses poses(&haptic);
  poses.Hold(100, Away());
  poses.Hold(300, Press());
  ASSERT_FALSE(poses.models().empty());
  const double force = poses.models().back().force_n.norm();
  EXPECT_GT(force, 1.0);
  const double dropped_after = Dropped(daemon);
  EXPECT_GE(dropped_after, dropped_more);

  daemon.Signal(SIGTERM);
  EXPECT_EQ(daemon.WaitForExit(10'000), 0);  // it reads the log meanwhile
  const std::string& log = daemon.ReadLog();
  const size_t last = log.rfind("log lines dropped");
  ASSERT_NE(last, std::string::npos) << log.substr(log.size() - std::min<size_t>(log.size(), 2000));
  // Every session's two lines were written or counted dropped.
  const auto count = [&](const char* what) {
    size_t n = 0;
    for (size_t at = 0; (at = log.find(what, at)) != std::string::npos; ++at) ++n;
    return n;
  };
  const size_t written = count("\n"), session_lines = count(" opened: ") + count("said goodbye");
  const double dropped_at_exit = std::stod(log.substr(log.rfind("; ", last) + 2));
  EXPECT_LE(session_lines, 2u * sessions + 1);  // the observers' and the haptic session's
  EXPECT_GE(written + dropped_at_exit, 2.0 * sessions + 1);
  std::printf(
      "unread log: stderr read up to %zu bytes; the pipe (%zu bytes) full with %zu unread "
      "after %d sessions, %.0f lines dropped; 100 sessions more all welcomed, %.0f dropped; "
      "a haptic session's 400 poses: force %.3f N, %.0f dropped; after SIGTERM (exit 0) %zu "
      "lines written (%zu of sessions), %.0f dropped; the log's last line: %s\n",
      log_read, capacity, unread, sessions - 100, dropped_full, dropped_more, force, dropped_after,
      written, session_lines, dropped_at_exit,
      log.substr(log.rfind('\n', last) + 1, log.find('\n', last) - log.rfind('\n', last) - 1)
          .c_str());
}

}  // namespace
}  // namespace hapfem::reliability
