#pragma once
// A minimal HTTP/1.0 server for the operator's endpoints on loopback: GET /metrics
// (Prometheus text) and GET /healthz ("ok" while the loop ticks, 503 otherwise). One request per
// connection, bounded request size and time, at most kMaxConnections at once and
// kMaxRequestsPerS answered (beyond: 503); out of descriptors (EMFILE), the acceptor waits
// before it tries again instead of spinning. Runs on the HTTP thread (its own io_context), never
// on the network thread that carries the poses.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <asio/io_context.hpp>
#include <asio/ip/tcp.hpp>
#include <asio/steady_timer.hpp>

#include "server/rate_limiter.h"

namespace hapfem::server {

struct HttpResponse {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

class HttpServer {
 public:
  using Handler = std::function<HttpResponse(const std::string& path)>;
  /// Listens on 127.0.0.1:port. @throws std::system_error naming the port (e.g. in use).
  HttpServer(asio::io_context* io, uint16_t port, Handler handler);
  void Start();
  uint16_t port() const { return acceptor_.local_endpoint().port(); }

  static constexpr int kMaxConnections = 64;
  static constexpr double kMaxRequestsPerS = 50;

 private:
  void Accept();

  asio::ip::tcp::acceptor acceptor_;
  asio::steady_timer backoff_;
  Handler handler_;
  std::shared_ptr<int> open_connections_ = std::make_shared<int>(0);
  TokenBucket requests_{kMaxRequestsPerS, kMaxRequestsPerS / 2};
};

}  // namespace hapfem::server
