#include "clients/server_metrics.h"

#include <asio/connect.hpp>
#include <asio/io_context.hpp>
#include <asio/ip/tcp.hpp>
#include <asio/read.hpp>
#include <asio/write.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>

namespace hapfem::client {

std::string HttpGet(const std::string& host, uint16_t port, const std::string& path,
                    int timeout_ms) {
  // Resolve, connect, send, read to the end, each step asynchronous on an io_context of its
  // own, all bounded by one deadline.
  asio::io_context io;
  asio::ip::tcp::resolver resolver(io);
  asio::ip::tcp::socket socket(io);
  const std::string request = "GET " + path + " HTTP/1.0\r\nHost: " + host + "\r\n\r\n";
  std::string response;
  bool complete = false;
  resolver.async_resolve(host, std::to_string(port), [&](const std::error_code& e, auto found) {
    if (e) return;
    asio::async_connect(socket, found, [&](const std::error_code& connected, const auto&) {
      if (connected) return;
      asio::async_write(socket, asio::buffer(request), [&](const std::error_code& sent, size_t) {
        if (sent) return;
        asio::async_read(socket, asio::dynamic_buffer(response),
                         [&](const std::error_code& read, size_t) {
                           complete = read == asio::error::eof;  // HTTP/1.0: the server closes
                         });
      });
    });
  });
  io.run_for(std::chrono::milliseconds(timeout_ms));
  return complete ? response : "";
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
