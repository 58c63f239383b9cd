#pragma once
// A minimal protocol client for the integration tests: one UDP socket on 127.0.0.1, the
// envelope bookkeeping (sequences, echo, control ack) and the handshake. It counts every byte
// both ways, for the anti-amplification test. Every receive is bounded by a timeout. In the
// sealed mode it speaks the handshake only (it holds no session keys).

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "protocol/clock_sync.h"
#include "protocol/codec.h"
#include "protocol/sealing.h"

namespace hapfem::server::testing {

struct Received {
  protocol::Datagram datagram;
  size_t size = 0;
  int64_t received_ns = 0;  // steady clock when recv returned it
};

/// Whether a received datagram holds message M; the message.
template <typename M>
bool Is(const Received& r) {
  return std::holds_alternative<M>(r.datagram.message);
}
template <typename M>
const M& As(const Received& r) {
  return std::get<M>(r.datagram.message);
}
/// Whether a handshake ended in a Welcome.
inline bool Welcomed(const std::optional<Received>& reply) {
  return reply && Is<protocol::Welcome>(*reply);
}

class UdpTestClient {
 public:
  /// @param loopback_host binds to 127.0.0.<loopback_host> (a source address of its own).
  explicit UdpTestClient(uint16_t server_port, uint8_t loopback_host = 1);
  ~UdpTestClient();

  /// The sealed mode's handshake (docs/PROTOCOL.md section 11): what Send sends is sealed with
  /// the handshake key, what comes sealed so is opened, and the Connect carries a public key.
  /// Session datagrams are counted (session_sealed()), not read.
  void SealHandshakes(const protocol::Key& pre_shared_key);

  /// Sends bytes as they are.
  void SendRaw(std::span<const uint8_t> bytes);
  /// Sends a message on a channel with a full envelope; Control messages take the next control
  /// sequence unless `repeat_control` (unreliable ones: Ping, Pong, Goodbye).
  size_t Send(wire::Channel channel, const protocol::Message& message, bool repeat_control = false);
  /// The next datagram that decodes, within timeout_ms (undecodable ones are counted).
  std::optional<Received> Receive(int timeout_ms);
  /// Receives until pred holds for a datagram (returned) or timeout_ms passes.
  std::optional<Received> ReceiveUntil(const std::function<bool(const Received&)>& pred,
                                       int timeout_ms);

  /// A Hello of `role` padded to 256 bytes.
  protocol::Hello MakeHello(wire::Role role, std::vector<wire::StreamRate> streams) const;
  /// MakeHello(role, {}) as a whole datagram (Control 1, no session), to seal or send raw.
  std::vector<uint8_t> EncodedHello(wire::Role role) const;
  /// Hello -> Challenge -> Connect -> Welcome or Reject (returned as received).
  std::optional<Received> Handshake(const protocol::Hello& hello, int timeout_ms = 3000);

  uint64_t session_id() const { return session_id_; }
  /// The sequence the last datagram sent on `channel` carried.
  uint32_t last_sequence(wire::Channel channel) const {
    return sequence_[static_cast<int>(channel)];
  }
  /// The bytes of the newest datagram sent, as they went (sealed, if so): to replay them.
  const std::vector<uint8_t>& last_sent() const { return last_sent_; }
  /// The newest reliable Control sequence sent.
  uint32_t control_sequence() const { return control_sequence_; }
  uint64_t bytes_sent() const { return bytes_sent_; }
  uint64_t bytes_received() const { return bytes_received_; }
  uint64_t undecodable() const { return undecodable_; }
  /// The sealed mode: datagrams received that did not open with the handshake key, and session
  /// datagrams received.
  uint64_t unopened() const { return unopened_; }
  uint64_t session_sealed() const { return session_sealed_; }

 private:
  bool SequenceNewerThanAck(uint32_t sequence) const {
    return static_cast<int32_t>(sequence - control_ack_) > 0;
  }

  int fd_ = -1;
  uint16_t server_port_;
  uint64_t session_id_ = 0;
  uint32_t sequence_[7] = {};
  uint32_t control_sequence_ = 0;
  protocol::Envelope newest_;
  uint32_t control_ack_ = 0;
  uint64_t bytes_sent_ = 0, bytes_received_ = 0, undecodable_ = 0;
  uint64_t unopened_ = 0, session_sealed_ = 0;
  protocol::Encoder encoder_;
  std::optional<protocol::HandshakeSealer> sealer_;
  protocol::PublicKey public_key_{};  // for the Connect (no session keys are derived)
  std::array<uint8_t, protocol::kMaxSealedBytes> sealed_{};
  std::vector<uint8_t> last_sent_;
};

int64_t SteadyNowNs();

/// Sends a command and waits for its result (nothing if none came within timeout_ms).
std::optional<protocol::CommandResult> Command(UdpTestClient* client, wire::CommandKind kind,
                                               const std::string& argument, uint32_t id,
                                               int timeout_ms = 5000);

}  // namespace hapfem::server::testing
