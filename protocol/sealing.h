#pragma once
// The sealed mode (docs/PROTOCOL.md section 11): with a pre-shared key, every datagram is an
// AEAD box (libsodium) around a plain one:
//
//   "HFSL" | kind (1 byte) | id (8, little-endian) | nonce | ciphertext | tag (16)
//
// - kind 1, handshake (Hello, Challenge, Connect, Welcome, Reject): XChaCha20-Poly1305 under
//   the handshake key (derived from the pre-shared key), a random 24-byte nonce; the id is the
//   key's id (KeyId), so that a server holding a key per client knows which opens it (0 from
//   older clients: the server's shared key). Without the key no Hello opens, so a stranger
//   gets no reply at all.
// - kind 2, session: ChaCha20-Poly1305 (IETF) under the session's key for that direction, the
//   nonce an 8-byte counter, one per datagram sent, never repeated. The session keys come from
//   an X25519 exchange at connect (the public keys ride in the Connect and the Welcome) mixed
//   with the pre-shared key, so every session has keys of its own: no key and nonce pair is
//   ever used twice, also across server restarts.
// The header (everything before the ciphertext) is the associated data. A receiver keeps a
// replay window of kReplayWindow counters per session: a counter seen before, or older than
// the window, is refused. Nothing here allocates after construction.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>

#include "protocol/wire.h"

namespace hapfem::protocol {

using Key = std::array<uint8_t, 32>;
using PublicKey = std::array<uint8_t, 32>;

inline constexpr uint8_t kSealedHandshake = 1, kSealedSession = 2;
inline constexpr size_t kSealedHeaderBytes = 4 + 1 + 8;
inline constexpr size_t kHandshakeNonceBytes = 24, kSessionNonceBytes = 8, kTagBytes = 16;
/// Bytes a sealed datagram adds to its plain one.
inline constexpr size_t kHandshakeOverhead = kSealedHeaderBytes + kHandshakeNonceBytes + kTagBytes;
inline constexpr size_t kSessionOverhead = kSealedHeaderBytes + kSessionNonceBytes + kTagBytes;
/// Counters a receiver remembers: more than a second of datagrams at 1 kHz.
inline constexpr uint64_t kReplayWindow = 2048;
/// The largest sealed datagram (a plain one of kMaxDatagramBytes, sealed as a handshake).
inline constexpr size_t kMaxSealedBytes = wire::kMaxDatagramBytes + kHandshakeOverhead;

/// Reads a key file: 64 hexadecimal digits (a trailing newline allowed), the file readable by
/// its owner only. @returns the key, or nullopt with *error naming the file and the problem.
std::optional<Key> ReadKeyFile(const std::filesystem::path& path, std::string* error);

/// A key's public name in the handshake's sealed header: 8 bytes derived from it (libsodium's
/// KDF, subkey 2 of the handshake's context), never 0. Reveals nothing of the key.
uint64_t KeyId(const Key& pre_shared_key);

/// Whether `bytes` are a sealed datagram (start with "HFSL"); its kind and id (a session
/// datagram's session id, a handshake datagram's key id).
struct SealedHeader {
  uint8_t kind = 0;
  uint64_t id = 0;
};
std::optional<SealedHeader> ReadSealedHeader(std::span<const uint8_t> bytes);

/// Handshake datagrams, under the key derived from the pre-shared key.
class HandshakeSealer {
 public:
  explicit HandshakeSealer(const Key& pre_shared_key);
  /// KeyId of the pre-shared key: written into the header of what this seals.
  uint64_t key_id() const { return key_id_; }
  /// Seals `plain` into out (at least plain.size() + kHandshakeOverhead bytes). @returns the
  /// sealed bytes (a prefix of out), empty if out is too small.
  std::span<const uint8_t> Seal(std::span<const uint8_t> plain, std::span<uint8_t> out) const;
  /// Opens a sealed handshake datagram into out (8-byte aligned, for the decoder). @returns
  /// the plain bytes, or empty if it is not a handshake datagram, or does not authenticate.
  std::span<const uint8_t> Open(std::span<const uint8_t> sealed, std::span<uint8_t> out) const;

 private:
  Key key_;
  uint64_t key_id_;
};

/// One side's ephemeral key pair for a session's exchange.
struct KeyPair {
  PublicKey public_key{};
  Key secret_key{};
  static KeyPair Generate();
};

/// The two directions' keys of a session.
struct SessionKeys {
  Key send{}, receive{};
};
/// The client's keys from its pair and the server's public key (as it came in the Welcome),
/// mixed with the pre-shared key; the server's likewise from the client's (in the Connect).
/// False if the peer's key is not 32 bytes or is unusable.
bool ClientSessionKeys(const KeyPair& client, std::span<const uint8_t> server,
                       const Key& pre_shared_key, SessionKeys* keys);
bool ServerSessionKeys(const KeyPair& server, std::span<const uint8_t> client,
                       const Key& pre_shared_key, SessionKeys* keys);

/// Whether a counter is new: seen before or older than kReplayWindow behind the newest is not.
class ReplayWindow {
 public:
  bool Fresh(uint64_t counter) const;
  /// Marks an authenticated counter as seen (call after Fresh and a successful open).
  void Mark(uint64_t counter);
  uint64_t newest() const { return newest_; }

 private:
  uint64_t newest_ = 0;                              // 0: nothing yet (counters start at 1)
  std::array<uint64_t, kReplayWindow / 64> seen_{};  // bit (c % kReplayWindow): counter c
};

/// A session's sealing: its keys, the next counter to send, the replay window of what came.
class SessionSealer {
 public:
  enum class Opened { kOk, kNotSession, kForged, kReplayed };

  SessionSealer() = default;
  SessionSealer(uint64_t session_id, const SessionKeys& keys);
  bool ready() const { return ready_; }

  /// Seals `plain` with the next counter into out (at least plain.size() + kSessionOverhead).
  /// @returns the sealed bytes, empty if out is too small (the counter is not used then).
  std::span<const uint8_t> Seal(std::span<const uint8_t> plain, std::span<uint8_t> out);
  /// Opens a session datagram of this session into out (8-byte aligned). On kOk *plain holds
  /// the plain bytes.
  Opened Open(std::span<const uint8_t> sealed, std::span<uint8_t> out,
              std::span<const uint8_t>* plain);
  uint64_t sent() const { return next_counter_ - 1; }

 private:
  bool ready_ = false;
  uint64_t session_id_ = 0;
  SessionKeys keys_;
  uint64_t next_counter_ = 1;
  ReplayWindow window_;
};

}  // namespace hapfem::protocol
