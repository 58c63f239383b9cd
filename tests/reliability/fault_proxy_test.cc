// The fault proxy itself: what it does to numbered datagrams between two sockets of ours.
#include "fault_proxy.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <set>
#include <thread>
#include <vector>

#include "daemon_process.h"

namespace hapfem::reliability {
namespace {

using server::testing::BindLoopbackUdp;

// Sends datagrams 0..n-1 (a 4-byte number and padding) through the proxy, 1 per 100 us, and
// returns the numbers the far side received, in order (intact ones only).
std::vector<uint32_t> Through(FaultProxy* proxy, int server, int n, int* damaged) {
  const int c = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(proxy->port());
  std::vector<uint32_t> got;
  uint8_t buffer[256];
  const auto drain = [&](int wait_ms) {
    pollfd p{server, POLLIN, 0};
    while (poll(&p, 1, wait_ms) > 0) {
      const ssize_t k = recv(server, buffer, sizeof buffer, 0);
      uint32_t v;
      std::memcpy(&v, buffer, 4);
      bool intact = k == 64;
      for (int i = 4; intact && i < 64; ++i) intact = buffer[i] == static_cast<uint8_t>(v + i);
      if (intact) {
        got.push_back(v);
      } else {
        ++*damaged;
      }
    }
  };
  for (uint32_t i = 0; i < static_cast<uint32_t>(n); ++i) {
    std::memcpy(buffer, &i, 4);
    for (int j = 4; j < 64; ++j) buffer[j] = static_cast<uint8_t>(i + j);
    sendto(c, buffer, 64, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
    std::this_thread::sleep_for(std::chrono::microseconds(100));
    drain(0);
  }
  drain(50);
  close(c);
  return got;
}

TEST(FaultProxyTest, LossIsSeededAndEveryDatagramIsAccounted) {
  uint16_t port;
  const int server = BindLoopbackUdp(&port);
  Impairment m;
  m.loss = 0.2;
  FaultProxy proxy(port, m, {}, 7);
  int damaged = 0;
  const std::vector<uint32_t> got = Through(&proxy, server, 2000, &damaged);
  const ProxyCounts c = proxy.to_server();
  EXPECT_EQ(c.in, 2000u);
  EXPECT_TRUE(c.balanced());
  EXPECT_EQ(got.size(), c.delivered);
  EXPECT_NEAR(c.lost / 2000.0, 0.2, 0.03);  // 3.4 sigma of a binomial(2000, 0.2)
  EXPECT_EQ(damaged, 0);
  close(server);
}

TEST(FaultProxyTest, DuplicationReorderingAndDamageHappenAsAsked) {
  uint16_t port;
  const int server = BindLoopbackUdp(&port);
  Impairment m;
  m.duplicate = 0.1;
  m.reorder = 0.1;
  m.reorder_ms = 2;
  m.corrupt = 0.05;
  m.truncate = 0.05;
  FaultProxy proxy(port, m, {}, 11);
  int damaged = 0;
  const std::vector<uint32_t> got = Through(&proxy, server, 2000, &damaged);
  const ProxyCounts c = proxy.to_server();
  EXPECT_TRUE(c.balanced());
  EXPECT_GT(c.duplicated, 100u);
  EXPECT_GT(c.reordered, 100u);
  int out_of_order = 0;
  std::set<uint32_t> seen;
  int repeats = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    out_of_order += i > 0 && got[i] < got[i - 1];
    repeats += !seen.insert(got[i]).second;
  }
  EXPECT_GT(out_of_order, 50);
  EXPECT_GT(repeats, 50);
  // Damaged: every truncated one, and the corrupted ones whose flips hit the payload.
  EXPECT_GE(damaged, static_cast<int>(c.truncated));
  EXPECT_LE(damaged, static_cast<int>(c.truncated + 2 * c.corrupted));
  close(server);
}

TEST(FaultProxyTest, ABlackoutPassesNothing) {
  uint16_t port;
  const int server = BindLoopbackUdp(&port);
  FaultProxy proxy(port, {}, {}, 3);
  proxy.Blackout(0, 10000);
  int damaged = 0;
  EXPECT_TRUE(Through(&proxy, server, 200, &damaged).empty());
  EXPECT_EQ(proxy.to_server().blackout_lost, 200u);
  close(server);
}

}  // namespace
}  // namespace hapfem::reliability
