#pragma once
// The network thread's I/O (Asio): the UDP socket, the wake-up from the simulation thread
// (an eventfd it writes after every tick), and the housekeeping timer. Everything it receives
// goes to the SessionManager; everything the SessionManager sends goes out through Send.
// Network thread only (the thread that runs the io_context).

#include <array>
#include <cstdint>
#include <functional>
#include <memory>

#include <asio/io_context.hpp>
#include <asio/ip/udp.hpp>
#include <asio/posix/stream_descriptor.hpp>
#include <asio/steady_timer.hpp>

#include "server/daemon_config.h"
#include "server/session_manager.h"

namespace hapfem::server {

class Network final : public DatagramSink {
 public:
  /// Binds the socket. @param notify_fd the eventfd the simulation writes after every tick.
  /// @throws std::system_error (e.g. the port is in use), naming the address.
  Network(asio::io_context* io, const DaemonConfig& config, Simulation* simulation, int notify_fd);
  ~Network() override;

  /// Starts receiving, waiting for ticks and the housekeeping timer.
  /// @param every_housekeeping called after each housekeeping pass (logging, watchdog).
  void Start(std::function<void(int64_t now_ns)> every_housekeeping);
  bool Send(const asio::ip::udp::endpoint& to, std::span<const uint8_t> bytes) override;

  uint16_t port() const { return socket_.local_endpoint().port(); }
  SessionManager& sessions() { return *sessions_; }

 private:
  void Receive();
  void WaitForTick();
  void ScheduleHousekeeping();

  asio::ip::udp::socket socket_;
  asio::posix::stream_descriptor notify_;
  asio::steady_timer timer_;
  std::unique_ptr<SessionManager> sessions_;
  std::function<void(int64_t)> every_housekeeping_;
  asio::ip::udp::endpoint from_;
  std::array<uint8_t, 2048> receive_buffer_{};  // larger datagrams are refused as too long
  uint64_t notify_value_ = 0;
};

}  // namespace hapfem::server
