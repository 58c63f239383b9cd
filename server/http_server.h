#pragma once
// A minimal HTTP/1.0 server for the operator's endpoints on loopback: GET /metrics
// (Prometheus text) and GET /healthz ("ok" while the loop ticks, 503 otherwise). One request per
// connection, bounded request size and time. Network thread (the io_context's).

#include <cstdint>
#include <functional>
#include <string>

#include <asio/io_context.hpp>
#include <asio/ip/tcp.hpp>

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

 private:
  void Accept();

  asio::ip::tcp::acceptor acceptor_;
  Handler handler_;
};

}  // namespace hapfem::server
