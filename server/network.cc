#include "server/network.h"

#include <asio/ip/address.hpp>
#include <asio/read.hpp>

#include <chrono>
#include <system_error>

#include "server/clock.h"

namespace hapfem::server {
namespace {

constexpr auto kHousekeepingPeriod = std::chrono::milliseconds(5);

}  // namespace

Network::Network(asio::io_context* io, const DaemonConfig& config, Simulation* simulation,
                 int notify_fd)
    : socket_(*io), notify_(*io), timer_(*io) {
  const asio::ip::udp::endpoint local(asio::ip::make_address(config.network.bind_address),
                                      config.network.port);
  socket_.open(local.protocol());
  socket_.set_option(asio::socket_base::receive_buffer_size(config.network.socket_buffer_bytes));
  socket_.set_option(asio::socket_base::send_buffer_size(config.network.socket_buffer_bytes));
  std::error_code error;
  socket_.bind(local, error);
  if (error) {
    throw std::system_error(error, "cannot bind UDP " + config.network.bind_address + ":" +
                                       std::to_string(config.network.port));
  }
  socket_.non_blocking(true);  // a full send buffer drops (and counts) instead of waiting
  notify_.assign(notify_fd);
  sessions_ = std::make_unique<SessionManager>(config, simulation, this, MonotonicNowNs());
}

Network::~Network() {
  notify_.release();  // the owner closes the eventfd
}

void Network::Start(std::function<void(int64_t)> every_housekeeping) {
  every_housekeeping_ = std::move(every_housekeeping);
  Receive();
  WaitForTick();
  ScheduleHousekeeping();
}

bool Network::Send(const asio::ip::udp::endpoint& to, std::span<const uint8_t> bytes) {
  std::error_code error;
  socket_.send_to(asio::buffer(bytes.data(), bytes.size()), to, 0, error);
  return !error;
}

void Network::Receive() {
  socket_.async_receive_from(
      asio::buffer(receive_buffer_), from_, [this](const std::error_code& error, size_t size) {
        if (error == asio::error::operation_aborted) return;
        // Other errors (e.g. ICMP port unreachable of an earlier send)
        // concern no datagram: receive again.
        if (!error) {
          sessions_->OnDatagram(from_, {receive_buffer_.data(), size}, MonotonicNowNs());
        }
        Receive();
      });
}

void Network::WaitForTick() {
  notify_.async_read_some(asio::buffer(&notify_value_, sizeof notify_value_),
                          [this](const std::error_code& error, size_t) {
                            if (error == asio::error::operation_aborted) return;
                            sessions_->Service(MonotonicNowNs());
                            WaitForTick();
                          });
}

void Network::ScheduleHousekeeping() {
  timer_.expires_after(kHousekeepingPeriod);
  timer_.async_wait([this](const std::error_code& error) {
    if (error == asio::error::operation_aborted) return;
    const int64_t now_ns = MonotonicNowNs();
    sessions_->Service(now_ns);
    if (every_housekeeping_) every_housekeeping_(now_ns);
    ScheduleHousekeeping();
  });
}

}  // namespace hapfem::server
