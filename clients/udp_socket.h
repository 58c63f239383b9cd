#pragma once
// A connected UDP socket to the server, on standalone Asio (no system calls of its own, so the
// client library builds wherever Asio does). Send may be called from any thread while the
// network thread waits in Receive (see udp_socket.cc for why that is safe); each of the two
// from one thread at a time. Asio stays out of this header: programs that include the client
// headers need no Asio.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace hapfem::client {

class UdpSocket {
 public:
  /// Resolves `host` (a name or an IPv4/IPv6 address) and connects to host:port.
  /// @throws std::runtime_error naming the host and port if either fails.
  UdpSocket(const std::string& host, uint16_t port);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  /// One datagram, without waiting; false if the system refused it (e.g. nobody listens, or
  /// the send buffer is full).
  bool Send(std::span<const uint8_t> bytes);
  /// Waits up to timeout_ms (0: do not wait) for one datagram. @returns its size, 0 if none
  /// came.
  size_t Receive(std::span<uint8_t> buffer, int timeout_ms);
  /// The system's handle of the socket (a descriptor on POSIX, a SOCKET on Windows), for a
  /// tool that waits on many sockets at once (hapfem-load).
  std::intptr_t native_handle() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hapfem::client
