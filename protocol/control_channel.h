#pragma once
// Reliable delivery of Control datagrams for one session (docs/PROTOCOL.md section 4, "Control
// delivery"): the sender keeps each reliable datagram until the peer's cumulative control_ack
// covers it and retransmits the same bytes after max(2 x smoothed round trip, 20 ms), doubling
// up to 1 s, at most 10 times; the receiver processes them in sequence order. Unreliable
// Control datagrams (Challenge, Ping, Pong, Goodbye) take no sequence of their own: they repeat
// the newest reliable one and are processed on arrival. One thread only (the network thread of
// either side).

#include <array>
#include <cstdint>
#include <span>

#include "protocol/wire.h"

namespace hapfem::protocol {

/// Serial-number order (RFC 1982) of 32-bit sequences: a is newer than b.
inline bool SequenceNewer(uint32_t a, uint32_t b) { return static_cast<int32_t>(a - b) > 0; }

class ControlSender {
 public:
  static constexpr int kWindow = 16;            // reliable datagrams in flight, at most
  static constexpr int kMaxTransmissions = 11;  // the first and 10 retransmissions
  static constexpr int64_t kMinTimeoutNs = 20'000'000;
  static constexpr int64_t kMaxTimeoutNs = 1'000'000'000;

  /// @param first_sequence the sequence of the first reliable datagram.
  explicit ControlSender(uint32_t first_sequence = 1) : next_(first_sequence) {}

  /// The sequence for the next reliable datagram (Take it when sending).
  uint32_t next_sequence() const { return next_; }
  /// The newest reliable sequence taken (what unreliable Control datagrams carry).
  uint32_t newest_sequence() const { return next_ - 1; }
  bool window_full() const { return in_flight_ == kWindow; }

  /// Keeps a reliable datagram (sequence next_sequence(), which advances) for retransmission.
  /// @returns false (and keeps nothing) if the window is full.
  bool Keep(std::span<const uint8_t> bytes, int64_t now_ns, int64_t timeout_ns);
  /// The peer has every sequence up to `ack`.
  void Acknowledge(uint32_t ack);

  /// Calls send(sequence, bytes) for every kept datagram whose timer ran out, and doubles its
  /// timeout.
  /// @returns false if a datagram ran out of transmissions: the session is lost.
  template <typename Send>
  bool Retransmit(int64_t now_ns, Send send);
  /// Sends the kept datagram of this sequence at once (a repeated request for it); false if
  /// it is not kept.
  template <typename Send>
  bool SendAgain(uint32_t sequence, Send send);

  int64_t retransmissions() const { return retransmissions_; }

 private:
  struct Kept {
    bool used = false;
    uint32_t sequence = 0;
    int transmissions = 0;
    int64_t due_ns = 0, timeout_ns = 0;
    uint16_t size = 0;
    // Aligned as a receive buffer is: FlatBuffers reads its fields in place.
    alignas(8) std::array<uint8_t, wire::kMaxDatagramBytes> bytes;
  };
  std::array<Kept, kWindow> kept_{};
  uint32_t next_;
  int in_flight_ = 0;
  int64_t retransmissions_ = 0;
};

class ControlReceiver {
 public:
  /// @param expected the next sequence to process.
  explicit ControlReceiver(uint32_t expected = 1) : expected_(expected) {}
  enum class Order { kNext, kDuplicate, kAhead };
  Order Classify(uint32_t sequence) const {
    if (sequence == expected_) return Order::kNext;
    return SequenceNewer(sequence, expected_) ? Order::kAhead : Order::kDuplicate;
  }
  /// The datagram of sequence expected() was processed.
  void Advance() { ++expected_; }
  uint32_t expected() const { return expected_; }
  /// Cumulative acknowledgement to send: the highest sequence processed in order.
  uint32_t ack() const { return expected_ - 1; }

 private:
  uint32_t expected_;
};

template <typename Send>
bool ControlSender::Retransmit(int64_t now_ns, Send send) {
  for (Kept& k : kept_) {
    if (!k.used || now_ns < k.due_ns) continue;
    if (k.transmissions >= kMaxTransmissions) return false;
    send(k.sequence, std::span<const uint8_t>(k.bytes.data(), k.size));
    ++k.transmissions;
    ++retransmissions_;
    k.timeout_ns = std::min(2 * k.timeout_ns, kMaxTimeoutNs);
    k.due_ns = now_ns + k.timeout_ns;
  }
  return true;
}

template <typename Send>
bool ControlSender::SendAgain(uint32_t sequence, Send send) {
  for (Kept& k : kept_) {
    if (k.used && k.sequence == sequence) {
      send(std::span<const uint8_t>(k.bytes.data(), k.size));
      return true;
    }
  }
  return false;
}

}  // namespace hapfem::protocol
