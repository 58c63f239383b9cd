#include "protocol/sealing.h"

#include <sodium.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>

namespace hapfem::protocol {
namespace {

constexpr uint8_t kMagic[4] = {'H', 'F', 'S', 'L'};
constexpr char kKdfContext[crypto_kdf_CONTEXTBYTES + 1] = "hapfemHS";  // 8 bytes
constexpr char kSessionLabel[] = "hapfem session key";

static_assert(crypto_aead_xchacha20poly1305_ietf_NPUBBYTES == kHandshakeNonceBytes);
static_assert(crypto_aead_xchacha20poly1305_ietf_ABYTES == kTagBytes);
static_assert(crypto_aead_chacha20poly1305_ietf_ABYTES == kTagBytes);
static_assert(crypto_kx_PUBLICKEYBYTES == 32 && crypto_kx_SECRETKEYBYTES == 32);
static_assert(crypto_kx_SESSIONKEYBYTES == 32);

void InitSodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not be initialised");
}

void WriteLittleEndian(uint64_t v, uint8_t* out) {
  for (int i = 0; i < 8; ++i) out[i] = static_cast<uint8_t>(v >> (8 * i));
}

uint64_t ReadLittleEndian(const uint8_t* in) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(in[i]) << (8 * i);
  return v;
}

void WriteHeader(uint8_t kind, uint64_t id, uint8_t* out) {
  std::memcpy(out, kMagic, 4);
  out[4] = kind;
  WriteLittleEndian(id, out + 5);
}

// A session key: the exchange's key for that direction, keyed with the pre-shared key.
Key Mix(const uint8_t* exchanged, const Key& pre_shared_key) {
  uint8_t message[sizeof kSessionLabel + crypto_kx_SESSIONKEYBYTES];
  std::memcpy(message, kSessionLabel, sizeof kSessionLabel);
  std::memcpy(message + sizeof kSessionLabel, exchanged, crypto_kx_SESSIONKEYBYTES);
  Key key;
  crypto_generichash(key.data(), key.size(), message, sizeof message, pre_shared_key.data(),
                     pre_shared_key.size());
  sodium_memzero(message, sizeof message);
  return key;
}

}  // namespace

std::optional<Key> ReadKeyFile(const std::filesystem::path& path, std::string* error) {
  const std::string where = path.string() + ": ";
  std::error_code status_error;
  const std::filesystem::file_status status = std::filesystem::status(path, status_error);
  if (status_error || !std::filesystem::exists(status)) {
    *error = where + "cannot open key file";
    return std::nullopt;
  }
  if (!std::filesystem::is_regular_file(status)) {
    *error = where + "the key file is not a regular file";
    return std::nullopt;
  }
  using std::filesystem::perms;
  const perms others = perms::group_all | perms::others_all;
  if ((status.permissions() & others) != perms::none) {
    *error = where + "the key file may be read by others than its owner (chmod 600 it)";
    return std::nullopt;
  }
  // Exactly what the format says, before anything is read: 64 digits and a line end.
  constexpr uintmax_t kMaxKeyFileBytes = 2 * sizeof(Key) + 2;
  std::error_code size_error;
  if (std::filesystem::file_size(path, size_error) > kMaxKeyFileBytes || size_error) {
    *error = where +
             "a key file holds 64 hexadecimal digits (32 bytes) and a line end, no more; e.g. "
             "from 'openssl rand -hex 32'";
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  std::string text{std::istreambuf_iterator<char>(in), {}};
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  Key key{};
  size_t length = 0;
  const char* end = nullptr;
  const bool ok = sodium_hex2bin(key.data(), key.size(), text.data(), text.size(), nullptr, &length,
                                 &end) == 0 &&
                  length == key.size() && end == text.data() + text.size();
  sodium_memzero(text.data(), text.size());
  if (!ok) {
    *error = where +
             "a key file holds 64 hexadecimal digits (32 bytes), e.g. from "
             "'openssl rand -hex 32'";
    return std::nullopt;
  }
  return key;
}

std::optional<SealedHeader> ReadSealedHeader(std::span<const uint8_t> bytes) {
  if (bytes.size() < kSealedHeaderBytes || std::memcmp(bytes.data(), kMagic, 4) != 0)
    return std::nullopt;
  return SealedHeader{bytes[4], ReadLittleEndian(bytes.data() + 5)};
}

uint64_t KeyId(const Key& pre_shared_key) {
  InitSodium();
  uint8_t subkey[crypto_kdf_BYTES_MIN];
  crypto_kdf_derive_from_key(subkey, sizeof subkey, 2, kKdfContext, pre_shared_key.data());
  const uint64_t id = ReadLittleEndian(subkey);
  sodium_memzero(subkey, sizeof subkey);
  return id != 0 ? id : 1;  // 0 names the shared key of an older client
}

// ------------------------------------------------------------------ handshake

HandshakeSealer::HandshakeSealer(const Key& pre_shared_key) : key_id_(KeyId(pre_shared_key)) {
  crypto_kdf_derive_from_key(key_.data(), key_.size(), 1, kKdfContext, pre_shared_key.data());
}

std::span<const uint8_t> HandshakeSealer::Seal(std::span<const uint8_t> plain,
                                               std::span<uint8_t> out) const {
  if (out.size() < plain.size() + kHandshakeOverhead) return {};
  WriteHeader(kSealedHandshake, key_id_, out.data());
  uint8_t* nonce = out.data() + kSealedHeaderBytes;
  randombytes_buf(nonce, kHandshakeNonceBytes);  // 192 random bits: never twice
  const size_t ad = kSealedHeaderBytes + kHandshakeNonceBytes;
  unsigned long long sealed = 0;
  crypto_aead_xchacha20poly1305_ietf_encrypt(out.data() + ad, &sealed, plain.data(), plain.size(),
                                             out.data(), ad, nullptr, nonce, key_.data());
  return out.first(ad + sealed);
}

std::span<const uint8_t> HandshakeSealer::Open(std::span<const uint8_t> sealed,
                                               std::span<uint8_t> out) const {
  const std::optional<SealedHeader> h = ReadSealedHeader(sealed);
  if (!h || h->kind != kSealedHandshake || sealed.size() < kHandshakeOverhead) return {};
  const size_t ad = kSealedHeaderBytes + kHandshakeNonceBytes;
  if (out.size() < sealed.size() - kHandshakeOverhead) return {};
  unsigned long long opened = 0;
  if (crypto_aead_xchacha20poly1305_ietf_decrypt(
          out.data(), &opened, nullptr, sealed.data() + ad, sealed.size() - ad, sealed.data(), ad,
          sealed.data() + kSealedHeaderBytes, key_.data()) != 0) {
    return {};
  }
  return out.first(opened);
}

// ------------------------------------------------------------------ session keys

KeyPair KeyPair::Generate() {
  InitSodium();
  KeyPair pair;
  crypto_kx_keypair(pair.public_key.data(), pair.secret_key.data());
  return pair;
}

namespace {

// crypto_kx_client_session_keys or crypto_kx_server_session_keys: (rx, tx, own public, own
// secret, peer public).
using Exchange = int (*)(unsigned char*, unsigned char*, const unsigned char*, const unsigned char*,
                         const unsigned char*);

bool SessionKeysFrom(Exchange exchange, const KeyPair& own, std::span<const uint8_t> peer,
                     const Key& pre_shared_key, SessionKeys* keys) {
  if (peer.size() != crypto_kx_PUBLICKEYBYTES) return false;
  uint8_t rx[crypto_kx_SESSIONKEYBYTES], tx[crypto_kx_SESSIONKEYBYTES];
  const bool ok = exchange(rx, tx, own.public_key.data(), own.secret_key.data(), peer.data()) == 0;
  if (ok) *keys = {Mix(tx, pre_shared_key), Mix(rx, pre_shared_key)};
  sodium_memzero(rx, sizeof rx);
  sodium_memzero(tx, sizeof tx);
  return ok;
}

}  // namespace

bool ClientSessionKeys(const KeyPair& client, std::span<const uint8_t> server,
                       const Key& pre_shared_key, SessionKeys* keys) {
  return SessionKeysFrom(crypto_kx_client_session_keys, client, server, pre_shared_key, keys);
}

bool ServerSessionKeys(const KeyPair& server, std::span<const uint8_t> client,
                       const Key& pre_shared_key, SessionKeys* keys) {
  return SessionKeysFrom(crypto_kx_server_session_keys, server, client, pre_shared_key, keys);
}

// ------------------------------------------------------------------ replay window

bool ReplayWindow::Fresh(uint64_t counter) const {
  if (counter == 0) return false;
  if (counter > newest_) return true;
  if (newest_ - counter >= kReplayWindow) return false;  // too old to tell: refused
  const uint64_t bit = counter % kReplayWindow;
  return (seen_[bit / 64] & (uint64_t{1} << (bit % 64))) == 0;
}

void ReplayWindow::Mark(uint64_t counter) {
  if (counter > newest_) {
    // Forget the counters that fall out of the window (at most the whole window).
    const uint64_t advance = std::min<uint64_t>(counter - newest_, kReplayWindow);
    for (uint64_t k = 1; k <= advance; ++k) {
      const uint64_t bit = (newest_ + k) % kReplayWindow;
      seen_[bit / 64] &= ~(uint64_t{1} << (bit % 64));
    }
    newest_ = counter;
  }
  const uint64_t bit = counter % kReplayWindow;
  seen_[bit / 64] |= uint64_t{1} << (bit % 64);
}

// ------------------------------------------------------------------ session

SessionSealer::SessionSealer(uint64_t session_id, const SessionKeys& keys)
    : ready_(true), session_id_(session_id), keys_(keys) {}

std::span<const uint8_t> SessionSealer::Seal(std::span<const uint8_t> plain,
                                             std::span<uint8_t> out) {
  if (!ready_ || out.size() < plain.size() + kSessionOverhead) return {};
  WriteHeader(kSealedSession, session_id_, out.data());
  const uint64_t counter = next_counter_++;
  uint8_t* field = out.data() + kSealedHeaderBytes;
  WriteLittleEndian(counter, field);
  uint8_t nonce[crypto_aead_chacha20poly1305_ietf_NPUBBYTES] = {};
  std::memcpy(nonce, field, kSessionNonceBytes);
  const size_t ad = kSealedHeaderBytes + kSessionNonceBytes;
  unsigned long long sealed = 0;
  crypto_aead_chacha20poly1305_ietf_encrypt(out.data() + ad, &sealed, plain.data(), plain.size(),
                                            out.data(), ad, nullptr, nonce, keys_.send.data());
  return out.first(ad + sealed);
}

SessionSealer::Opened SessionSealer::Open(std::span<const uint8_t> sealed, std::span<uint8_t> out,
                                          std::span<const uint8_t>* plain) {
  const std::optional<SealedHeader> h = ReadSealedHeader(sealed);
  if (!ready_ || !h || h->kind != kSealedSession || h->id != session_id_ ||
      sealed.size() < kSessionOverhead) {
    return Opened::kNotSession;
  }
  const uint64_t counter = ReadLittleEndian(sealed.data() + kSealedHeaderBytes);
  if (!window_.Fresh(counter)) return Opened::kReplayed;
  if (out.size() < sealed.size() - kSessionOverhead) return Opened::kForged;
  uint8_t nonce[crypto_aead_chacha20poly1305_ietf_NPUBBYTES] = {};
  std::memcpy(nonce, sealed.data() + kSealedHeaderBytes, kSessionNonceBytes);
  const size_t ad = kSealedHeaderBytes + kSessionNonceBytes;
  unsigned long long opened = 0;
  if (crypto_aead_chacha20poly1305_ietf_decrypt(out.data(), &opened, nullptr, sealed.data() + ad,
                                                sealed.size() - ad, sealed.data(), ad, nonce,
                                                keys_.receive.data()) != 0) {
    return Opened::kForged;
  }
  window_.Mark(counter);
  *plain = out.first(opened);
  return Opened::kOk;
}

}  // namespace hapfem::protocol
