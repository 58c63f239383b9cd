#pragma once
// A connected UDP socket to the server (POSIX; the one file a port to another OS replaces).
// Send may be called from any thread while another thread waits in Receive: both are plain
// system calls on the descriptor.

#include <cstddef>
#include <cstdint>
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

  /// One datagram; false if the system refused it (e.g. nobody listens: ECONNREFUSED).
  bool Send(std::span<const uint8_t> bytes);
  /// Waits up to timeout_ms (0: do not wait) for one datagram. @returns its size, 0 if none
  /// came.
  size_t Receive(std::span<uint8_t> buffer, int timeout_ms);
  /// The descriptor, to wait on several sockets at once (poll).
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

}  // namespace hapfem::client
