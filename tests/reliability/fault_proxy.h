#pragma once
// An in-process UDP proxy that impairs traffic between clients and hapfemd, for the
// reliability tests (Linux netem is not available on the test machines). Clients talk to
// 127.0.0.1:port(); each client address gets its own upstream socket to the server, so the
// server sees every client as its own peer. Per direction, seeded: loss, burst loss
// (Gilbert-Elliott), delay with jitter, reordering (an extra delay for some datagrams),
// duplication, truncation, corruption, and a blackout window in which nothing passes. Every
// datagram is counted: delivered, or dropped under exactly one cause. Its own thread; every
// wait bounded.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

namespace hapfem::reliability {

struct Impairment {
  double loss = 0;                     // independent loss probability
  double burst_enter = 0;              // Gilbert-Elliott: good -> bad per datagram
  double burst_leave = 0.3;            // bad -> good per datagram (in the bad state all are lost)
  double delay_ms = 0, jitter_ms = 0;  // uniform in [delay - jitter, delay + jitter]
  double reorder = 0;                  // probability of an extra delay of reorder_ms
  double reorder_ms = 3;
  double duplicate = 0;  // probability of a second copy (1 ms later)
  double truncate = 0;   // probability of cutting the datagram at a random length
  double corrupt = 0;    // probability of flipping 1-4 random bytes
};

struct ProxyCounts {
  uint64_t in = 0, delivered = 0, lost = 0, burst_lost = 0, blackout_lost = 0, pending = 0;
  uint64_t duplicated = 0, truncated = 0, corrupted = 0, reordered = 0;
  // Every datagram in is delivered (possibly changed), lost under one cause, or still held;
  // duplicates add one each.
  bool balanced() const {
    return in + duplicated == delivered + lost + burst_lost + blackout_lost + pending;
  }
};

class FaultProxy {
 public:
  FaultProxy(uint16_t server_port, const Impairment& to_server, const Impairment& to_client,
             uint32_t seed);
  ~FaultProxy();  // stops the thread; datagrams still held are dropped (not counted delivered)

  uint16_t port() const { return port_; }
  /// Nothing passes either way between now + start_ms and now + start_ms + length_ms.
  void Blackout(int start_ms, int length_ms);
  ProxyCounts to_server() const;
  ProxyCounts to_client() const;

 private:
  struct Held {
    int64_t due_ns;
    bool to_server;
    size_t upstream;  // the client it belongs to
    std::vector<uint8_t> bytes;
  };
  struct Direction {
    Impairment impairment;
    bool bad = false;  // Gilbert-Elliott state
    ProxyCounts counts;
  };
  void Run();
  void Take(bool to_server, size_t upstream, const uint8_t* data, size_t size, int64_t now_ns);
  size_t UpstreamFor(const void* address, unsigned length);  // creates it the first time
  void SendDue(int64_t now_ns);

  uint16_t server_port_, port_ = 0;
  int client_socket_ = -1;  // clients' side, 127.0.0.1:port_
  struct Upstream {
    std::vector<uint8_t> address;  // the client's sockaddr
    int socket;
  };
  std::vector<Upstream> upstreams_;
  std::mt19937_64 rng_;
  mutable std::mutex mutex_;
  Direction up_, down_;
  std::vector<Held> held_;
  int64_t blackout_from_ns_ = 0, blackout_to_ns_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace hapfem::reliability
