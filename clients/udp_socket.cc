#include "clients/udp_socket.h"

#include <asio/connect.hpp>
#include <asio/io_context.hpp>
#include <asio/ip/udp.hpp>
#include <chrono>
#include <stdexcept>
#include <system_error>

namespace hapfem::client {

// The socket is non-blocking. Receive waits for readability with async_wait on an io_context
// of its own, run by the receiving thread alone for at most the timeout, then reads without
// blocking. Send is a synchronous, non-blocking send from the caller's thread: it reads only
// the descriptor and the socket's state flags, which nothing changes after construction, so it
// may run while another thread's wait is pending (the same reasoning Asio's reactor relies on
// for one reader and one writer of a descriptor).
struct UdpSocket::Impl {
  asio::io_context io;
  asio::ip::udp::socket socket{io};
};

UdpSocket::UdpSocket(const std::string& host, uint16_t port) : impl_(std::make_unique<Impl>()) {
  const std::string where = host + ":" + std::to_string(port);
  std::error_code error;
  asio::ip::udp::resolver resolver(impl_->io);
  const auto found = resolver.resolve(host, std::to_string(port), error);
  if (error) throw std::runtime_error(where + ": cannot resolve: " + error.message());
  asio::connect(impl_->socket, found, error);
  if (error) throw std::runtime_error(where + ": cannot connect a UDP socket: " + error.message());
  impl_->socket.non_blocking(true, error);
  if (error)
    throw std::runtime_error(where + ": cannot make the socket non-blocking: " + error.message());
  // Vertex frames come in bursts of chunks; a smaller buffer only drops more of them.
  impl_->socket.set_option(asio::socket_base::receive_buffer_size(4 << 20), error);
}

UdpSocket::~UdpSocket() = default;

bool UdpSocket::Send(std::span<const uint8_t> bytes) {
  std::error_code error;
  const size_t sent = impl_->socket.send(asio::buffer(bytes.data(), bytes.size()), 0, error);
  return !error && sent == bytes.size();
}

size_t UdpSocket::Receive(std::span<uint8_t> buffer, int timeout_ms) {
  std::error_code error;
  size_t n = impl_->socket.receive(asio::buffer(buffer.data(), buffer.size()), 0, error);
  if (!error) return n;
  if (error != asio::error::would_block || timeout_ms <= 0) return 0;
  // Nothing waiting: wait for readability, at most timeout_ms.
  bool readable = false;
  impl_->io.restart();
  impl_->socket.async_wait(asio::socket_base::wait_read,
                           [&](const std::error_code& e) { readable = !e; });
  impl_->io.run_for(std::chrono::milliseconds(timeout_ms));
  if (!impl_->io.stopped()) {  // timed out: cancel the wait and let its handler run
    impl_->socket.cancel(error);
    impl_->io.run();
  }
  if (!readable) return 0;
  n = impl_->socket.receive(asio::buffer(buffer.data(), buffer.size()), 0, error);
  return error ? 0 : n;
}

std::intptr_t UdpSocket::native_handle() const {
  return static_cast<std::intptr_t>(impl_->socket.native_handle());
}

}  // namespace hapfem::client
