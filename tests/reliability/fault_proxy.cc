#include "fault_proxy.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace hapfem::reliability {
namespace {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

sockaddr_in Loopback(uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // 127.0.0.1 only
  a.sin_port = htons(port);
  return a;
}

}  // namespace

FaultProxy::FaultProxy(uint16_t server_port, const Impairment& to_server,
                       const Impairment& to_client, uint32_t seed)
    : server_port_(server_port), rng_(seed) {
  up_.impairment = to_server;
  down_.impairment = to_client;
  client_socket_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a = Loopback(0);
  socklen_t length = sizeof a;
  if (client_socket_ < 0 || bind(client_socket_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(client_socket_, reinterpret_cast<sockaddr*>(&a), &length) != 0)
    throw std::runtime_error("fault proxy: cannot bind 127.0.0.1");
  port_ = ntohs(a.sin_port);
  thread_ = std::thread([this] { Run(); });
}

FaultProxy::~FaultProxy() {
  stop_ = true;
  thread_.join();
  for (const Upstream& u : upstreams_) close(u.socket);
  close(client_socket_);
}

void FaultProxy::Blackout(int start_ms, int length_ms) {
  std::lock_guard lock(mutex_);
  blackout_from_ns_ = NowNs() + start_ms * 1'000'000LL;
  blackout_to_ns_ = blackout_from_ns_ + length_ms * 1'000'000LL;
}

ProxyCounts FaultProxy::to_server() const {
  std::lock_guard lock(mutex_);
  ProxyCounts c = up_.counts;
  c.pending = std::count_if(held_.begin(), held_.end(), [](const Held& h) { return h.to_server; });
  return c;
}

ProxyCounts FaultProxy::to_client() const {
  std::lock_guard lock(mutex_);
  ProxyCounts c = down_.counts;
  c.pending = std::count_if(held_.begin(), held_.end(), [](const Held& h) { return !h.to_server; });
  return c;
}

size_t FaultProxy::UpstreamFor(const void* address, unsigned length) {
  for (size_t i = 0; i < upstreams_.size(); ++i)
    if (upstreams_[i].address.size() == length &&
        std::memcmp(upstreams_[i].address.data(), address, length) == 0)
      return i;
  const int s = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  const sockaddr_in local = Loopback(0), server = Loopback(server_port_);
  if (s < 0 || bind(s, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0 ||
      connect(s, reinterpret_cast<const sockaddr*>(&server), sizeof server) != 0)
    throw std::runtime_error("fault proxy: cannot open an upstream socket");
  const auto* bytes = static_cast<const uint8_t*>(address);
  upstreams_.push_back({std::vector<uint8_t>(bytes, bytes + length), s});
  return upstreams_.size() - 1;
}

void FaultProxy::Take(bool to_server, size_t upstream, const uint8_t* data, size_t size,
                      int64_t now_ns) {
  Direction& d = to_server ? up_ : down_;
  const Impairment& m = d.impairment;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ++d.counts.in;
  if (now_ns >= blackout_from_ns_ && now_ns < blackout_to_ns_) {
    ++d.counts.blackout_lost;
    return;
  }
  if (d.bad) {
    if (u(rng_) < m.burst_leave) d.bad = false;
    ++d.counts.burst_lost;
    return;
  }
  if (m.burst_enter > 0 && u(rng_) < m.burst_enter) {
    d.bad = true;
    ++d.counts.burst_lost;
    return;
  }
  if (u(rng_) < m.loss) {
    ++d.counts.lost;
    return;
  }
  std::vector<uint8_t> bytes(data, data + size);
  if (size > 1 && u(rng_) < m.truncate) {
    bytes.resize(std::uniform_int_distribution<size_t>(1, size - 1)(rng_));
    ++d.counts.truncated;
  }
  if (!bytes.empty() && u(rng_) < m.corrupt) {
    const int flips = std::uniform_int_distribution<int>(1, 4)(rng_);
    for (int i = 0; i < flips; ++i)
      bytes[std::uniform_int_distribution<size_t>(0, bytes.size() - 1)(rng_)] ^=
          static_cast<uint8_t>(std::uniform_int_distribution<int>(1, 255)(rng_));
    ++d.counts.corrupted;
  }
  double delay_ms = m.delay_ms + (m.jitter_ms > 0 ? (2 * u(rng_) - 1) * m.jitter_ms : 0.0);
  if (u(rng_) < m.reorder) {
    delay_ms += m.reorder_ms;
    ++d.counts.reordered;
  }
  const int64_t due = now_ns + static_cast<int64_t>(std::max(0.0, delay_ms) * 1e6);
  if (u(rng_) < m.duplicate) {
    held_.push_back({due + 1'000'000, to_server, upstream, bytes});
    ++d.counts.duplicated;
  }
  held_.push_back({due, to_server, upstream, std::move(bytes)});
}

void FaultProxy::SendDue(int64_t now_ns) {
  for (size_t i = 0; i < held_.size();) {
    Held& h = held_[i];
    if (h.due_ns > now_ns) {
      ++i;
      continue;
    }
    const Upstream& u = upstreams_[h.upstream];
    if (h.to_server) {
      send(u.socket, h.bytes.data(), h.bytes.size(), MSG_DONTWAIT);
      ++up_.counts.delivered;
    } else {
      sendto(client_socket_, h.bytes.data(), h.bytes.size(), MSG_DONTWAIT,
             reinterpret_cast<const sockaddr*>(u.address.data()),
             static_cast<socklen_t>(u.address.size()));
      ++down_.counts.delivered;
    }
    h = std::move(held_.back());
    held_.pop_back();
  }
}

void FaultProxy::Run() {
  uint8_t buffer[2048];
  std::vector<pollfd> fds;
  while (!stop_) {
    {
      std::lock_guard lock(mutex_);
      fds.assign(1, {client_socket_, POLLIN, 0});
      for (const Upstream& u : upstreams_) fds.push_back({u.socket, POLLIN, 0});
    }
    poll(fds.data(), fds.size(), 1);
    std::lock_guard lock(mutex_);
    const int64_t now = NowNs();
    if (fds[0].revents & POLLIN) {
      for (int k = 0; k < 256; ++k) {
        sockaddr_in from{};
        socklen_t length = sizeof from;
        const ssize_t n = recvfrom(client_socket_, buffer, sizeof buffer, MSG_DONTWAIT,
                                   reinterpret_cast<sockaddr*>(&from), &length);
        if (n <= 0) break;
        Take(true, UpstreamFor(&from, length), buffer, static_cast<size_t>(n), now);
      }
    }
    for (size_t i = 1; i < fds.size(); ++i) {
      if (!(fds[i].revents & POLLIN)) continue;
      for (int k = 0; k < 256; ++k) {
        const ssize_t n = recv(fds[i].fd, buffer, sizeof buffer, MSG_DONTWAIT);
        if (n <= 0) break;
        Take(false, i - 1, buffer, static_cast<size_t>(n), now);
      }
    }
    SendDue(NowNs());
  }
}

}  // namespace hapfem::reliability
