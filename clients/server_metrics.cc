#include "clients/server_metrics.h"

#include <netdb.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>

namespace hapfem::client {

std::string HttpGet(const std::string& host, uint16_t port, const std::string& path,
                    int timeout_ms) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0) return "";
  std::string response;
  for (addrinfo* a = found; a != nullptr && response.empty(); a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    timeval timeout{timeout_ms / 1000, (timeout_ms % 1000) * 1000};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
    if (connect(fd, a->ai_addr, a->ai_addrlen) == 0) {
      const std::string request = "GET " + path + " HTTP/1.0\r\nHost: " + host + "\r\n\r\n";
      if (send(fd, request.data(), request.size(), MSG_NOSIGNAL) ==
          static_cast<ssize_t>(request.size())) {
        char buffer[4096];
        ssize_t n;
        while ((n = recv(fd, buffer, sizeof buffer, 0)) > 0) response.append(buffer, n);
      }
    }
    close(fd);
  }
  freeaddrinfo(found);
  return response;
}

double MetricValue(const std::string& metrics, const std::string& name_and_labels) {
  const size_t at = metrics.find("\n" + name_and_labels + " ");
  if (at == std::string::npos) return NAN;
  return std::strtod(metrics.c_str() + at + name_and_labels.size() + 2, nullptr);
}

std::string ProbeMetric(const std::string& name, int probe_slot) {
  return name + "{probe=\"" + std::to_string(probe_slot) + "\"}";
}

}  // namespace hapfem::client
