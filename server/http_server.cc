#include "server/http_server.h"

#include <asio/read_until.hpp>
#include <asio/steady_timer.hpp>
#include <asio/streambuf.hpp>
#include <asio/write.hpp>

#include <cerrno>
#include <chrono>
#include <istream>
#include <memory>
#include <system_error>

#include "server/clock.h"

namespace hapfem::server {
namespace {

constexpr size_t kMaxRequestBytes = 8192;
constexpr auto kRequestTimeout = std::chrono::seconds(2);
constexpr auto kAcceptBackoff = std::chrono::milliseconds(100);  // out of descriptors

const char* Reason(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 503:
      return "Service Unavailable";
    default:
      return "Bad Request";
  }
}

// One connection: read the request head, answer, close. Kept alive by its handlers.
class Connection : public std::enable_shared_from_this<Connection> {
 public:
  // @param allowed whether its request may be answered (the server's rate); else 503.
  // @param open the server's count of open connections, one of them this.
  Connection(asio::ip::tcp::socket socket, const HttpServer::Handler* handler, bool allowed,
             std::shared_ptr<int> open)
      : socket_(std::move(socket)),
        timer_(socket_.get_executor()),
        buffer_(kMaxRequestBytes),
        handler_(handler),
        allowed_(allowed),
        open_(std::move(open)) {
    ++*open_;
  }
  ~Connection() { --*open_; }

  void Start() {
    auto self = shared_from_this();
    timer_.expires_after(kRequestTimeout);
    timer_.async_wait([self](const std::error_code& e) {
      if (!e) self->socket_.close();
    });
    asio::async_read_until(socket_, buffer_, "\r\n\r\n",
                           [self](const std::error_code& e, size_t) { self->OnRequest(e); });
  }

 private:
  void OnRequest(const std::error_code& error) {
    HttpResponse response;
    if (error) {
      response = {400, "text/plain; charset=utf-8", "bad request\n"};
    } else {
      std::istream in(&buffer_);
      std::string method, target;
      in >> method >> target;
      if (method != "GET") {
        response = {405, "text/plain; charset=utf-8", "only GET\n"};
      } else if (!allowed_) {
        response = {503, "text/plain; charset=utf-8", "too many requests\n"};
      } else {
        response = (*handler_)(target);
      }
    }
    reply_ = "HTTP/1.0 " + std::to_string(response.status) + " " + Reason(response.status) +
             "\r\nContent-Type: " + response.content_type +
             "\r\nContent-Length: " + std::to_string(response.body.size()) +
             "\r\nConnection: close\r\n\r\n" + response.body;
    auto self = shared_from_this();
    asio::async_write(socket_, asio::buffer(reply_), [self](const std::error_code&, size_t) {
      std::error_code ignored;
      self->socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
      self->timer_.cancel();
    });
  }

  asio::ip::tcp::socket socket_;
  asio::steady_timer timer_;
  asio::streambuf buffer_;
  const HttpServer::Handler* handler_;
  bool allowed_;
  std::shared_ptr<int> open_;
  std::string reply_;
};

}  // namespace

HttpServer::HttpServer(asio::io_context* io, uint16_t port, Handler handler)
    : acceptor_(*io), backoff_(*io), handler_(std::move(handler)) {
  const asio::ip::tcp::endpoint local(asio::ip::address_v4::loopback(), port);
  acceptor_.open(local.protocol());
  acceptor_.set_option(asio::ip::tcp::acceptor::reuse_address(true));
  std::error_code error;
  acceptor_.bind(local, error);
  if (error) throw std::system_error(error, "cannot bind HTTP 127.0.0.1:" + std::to_string(port));
  acceptor_.listen();
}

void HttpServer::Start() { Accept(); }

void HttpServer::Accept() {
  acceptor_.async_accept([this](const std::error_code& error, asio::ip::tcp::socket socket) {
    if (error == asio::error::operation_aborted) return;
    if (error == asio::error::no_descriptors || error.value() == ENFILE) {
      // Out of descriptors: the pending connection stays queued; try again later rather than
      // spin on accept (a flood of idle connections at the descriptor limit).
      backoff_.expires_after(kAcceptBackoff);
      backoff_.async_wait([this](const std::error_code& e) {
        if (!e) Accept();
      });
      return;
    }
    if (!error && *open_connections_ < kMaxConnections) {
      const bool allowed = requests_.TryTake(MonotonicNowNs());
      std::make_shared<Connection>(std::move(socket), &handler_, allowed, open_connections_)
          ->Start();
    }  // (beyond kMaxConnections the socket is closed at once)
    Accept();
  });
}

}  // namespace hapfem::server
