#include "udp_test_client.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>

#include <gtest/gtest.h>

namespace hapfem::server::testing {

int64_t SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

UdpTestClient::UdpTestClient(uint16_t server_port, uint8_t loopback_host)
    : server_port_(server_port) {
  fd_ = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl((127u << 24) | loopback_host);  // 127.0.0.<host>
  EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof local), 0);
  sockaddr_in server{};
  server.sin_family = AF_INET;
  server.sin_port = htons(server_port_);
  server.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // tests talk to 127.0.0.1 only
  EXPECT_EQ(connect(fd_, reinterpret_cast<sockaddr*>(&server), sizeof server), 0);
  int buffer = 4 << 20;
  setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
}

UdpTestClient::~UdpTestClient() { close(fd_); }

void UdpTestClient::SealHandshakes(const protocol::Key& pre_shared_key) {
  sealer_.emplace(pre_shared_key);
  public_key_ = protocol::KeyPair::Generate().public_key;
}

void UdpTestClient::SendRaw(std::span<const uint8_t> bytes) {
  last_sent_.assign(bytes.begin(), bytes.end());
  if (send(fd_, bytes.data(), bytes.size(), 0) == static_cast<ssize_t>(bytes.size()))
    bytes_sent_ += bytes.size();
}

size_t UdpTestClient::Send(wire::Channel channel, const protocol::Message& message,
                           bool repeat_control) {
  protocol::Datagram d;
  d.envelope.session_id = session_id_;
  d.envelope.channel = channel;
  if (channel == wire::Channel::Control) {
    d.envelope.sequence = repeat_control ? control_sequence_ : ++control_sequence_;
  } else {
    d.envelope.sequence = ++sequence_[static_cast<int>(channel)];
  }
  d.envelope.send_time_ns = SteadyNowNs();
  d.envelope.echo_channel = newest_.channel;
  d.envelope.echo_sequence = newest_.sequence;
  d.envelope.echo_send_time_ns = newest_.send_time_ns;
  d.envelope.control_ack = control_ack_;
  d.message = message;
  std::span<const uint8_t> bytes = encoder_.Encode(d);
  EXPECT_FALSE(bytes.empty());
  if (sealer_) bytes = sealer_->Seal(bytes, sealed_);
  SendRaw(bytes);
  return bytes.size();
}

std::optional<Received> UdpTestClient::Receive(int timeout_ms) {
  const int64_t deadline = SteadyNowNs() + timeout_ms * 1'000'000LL;
  alignas(8) uint8_t buffer[protocol::kMaxSealedBytes];
  alignas(8) uint8_t opened[protocol::kMaxSealedBytes];
  for (;;) {
    const int64_t left_ms = (deadline - SteadyNowNs()) / 1'000'000;
    pollfd p{fd_, POLLIN, 0};
    if (left_ms < 0 || poll(&p, 1, static_cast<int>(left_ms)) <= 0) return std::nullopt;
    const ssize_t n = recv(fd_, buffer, sizeof buffer, 0);
    if (n <= 0) continue;
    bytes_received_ += n;
    Received r;
    r.size = static_cast<size_t>(n);
    r.received_ns = SteadyNowNs();
    std::span<const uint8_t> plain(buffer, r.size);
    if (sealer_) {
      const std::optional<protocol::SealedHeader> header = protocol::ReadSealedHeader(plain);
      if (header && header->kind == protocol::kSealedSession) {
        ++session_sealed_;
        continue;
      }
      plain = sealer_->Open(plain, opened);
      if (plain.empty()) {
        ++unopened_;
        continue;
      }
    }
    if (!protocol::Decode(plain, &r.datagram).ok()) {
      ++undecodable_;
      continue;
    }
    newest_ = r.datagram.envelope;
    const auto& m = r.datagram.message;
    const bool reliable = r.datagram.envelope.channel == wire::Channel::Control &&
                          !std::holds_alternative<protocol::Ping>(m) &&
                          !std::holds_alternative<protocol::Pong>(m) &&
                          !std::holds_alternative<protocol::Goodbye>(m) &&
                          !std::holds_alternative<protocol::Challenge>(m) &&
                          !std::holds_alternative<protocol::Reject>(m);
    if (reliable && SequenceNewerThanAck(r.datagram.envelope.sequence))
      control_ack_ = r.datagram.envelope.sequence;
    if (const auto* w = std::get_if<protocol::Welcome>(&m)) session_id_ = w->session_id;
    return r;
  }
}

std::optional<Received> UdpTestClient::ReceiveUntil(
    const std::function<bool(const Received&)>& pred, int timeout_ms) {
  const int64_t deadline = SteadyNowNs() + timeout_ms * 1'000'000LL;
  for (;;) {
    const int64_t left_ms = (deadline - SteadyNowNs()) / 1'000'000;
    if (left_ms < 0) return std::nullopt;
    std::optional<Received> r = Receive(static_cast<int>(left_ms));
    if (!r) return std::nullopt;
    if (pred(*r)) return r;
  }
}

protocol::Hello UdpTestClient::MakeHello(wire::Role role,
                                         std::vector<wire::StreamRate> streams) const {
  protocol::Hello h;
  h.role = role;
  h.client_name.Assign("integration-test");
  h.device_limits = wire::DeviceLimits(3.3f, 400.0f, 2.0f);
  h.streams.Assign(streams);
  h.sent_unix_ms = protocol::UnixNowMs();
  // Pad to 256 bytes: measure the unpadded size and add the difference.
  protocol::Datagram d;
  d.message = h;
  protocol::Encoder encoder;
  const size_t unpadded = encoder.Encode(d).size();
  h.padding_bytes = unpadded < 256 ? 256 - unpadded : 0;
  d.message = h;
  while (encoder.Encode(d).size() < 256) d.message = (++h.padding_bytes, h);
  return h;
}

std::vector<uint8_t> UdpTestClient::EncodedHello(wire::Role role) const {
  protocol::Datagram d;
  d.envelope.channel = wire::Channel::Control;
  d.envelope.sequence = 1;
  d.message = MakeHello(role, {});
  protocol::Encoder encoder;
  const std::span<const uint8_t> bytes = encoder.Encode(d);
  return {bytes.begin(), bytes.end()};
}

std::optional<Received> UdpTestClient::Handshake(const protocol::Hello& hello, int timeout_ms) {
  Send(wire::Channel::Control, hello);
  std::optional<Received> challenge = ReceiveUntil(
      [](const Received& r) {
        return std::holds_alternative<protocol::Challenge>(r.datagram.message) ||
               std::holds_alternative<protocol::Reject>(r.datagram.message);
      },
      timeout_ms);
  if (!challenge || std::holds_alternative<protocol::Reject>(challenge->datagram.message))
    return challenge;
  protocol::Connect connect;
  connect.cookie = std::get<protocol::Challenge>(challenge->datagram.message).cookie;
  connect.hello = hello;
  connect.hello.padding_bytes = 0;
  if (sealer_) connect.public_key.Assign(public_key_);
  Send(wire::Channel::Control, connect);
  return ReceiveUntil(
      [](const Received& r) {
        return std::holds_alternative<protocol::Welcome>(r.datagram.message) ||
               std::holds_alternative<protocol::Reject>(r.datagram.message);
      },
      timeout_ms);
}

std::optional<protocol::CommandResult> Command(UdpTestClient* client, wire::CommandKind kind,
                                               const std::string& argument, uint32_t id,
                                               int timeout_ms) {
  protocol::Command c;
  c.command_id = id;
  c.kind = kind;
  c.argument.Assign(argument);
  client->Send(wire::Channel::Control, c);
  const std::optional<Received> r = client->ReceiveUntil(
      [&](const Received& d) {
        const auto* result = std::get_if<protocol::CommandResult>(&d.datagram.message);
        return result && result->command_id == id;
      },
      timeout_ms);
  if (!r) return std::nullopt;
  return As<protocol::CommandResult>(*r);
}

}  // namespace hapfem::server::testing
