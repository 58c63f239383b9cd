#include "server/cookie_jar.h"

#include <sodium.h>

#include <cstring>
#include <stdexcept>

namespace hapfem::server {
namespace {

constexpr size_t kTimeBytes = kCookieTimeBytes;
constexpr size_t kMacBytes = kCookieBytes - kTimeBytes;

}  // namespace

CookieJar::CookieJar(int64_t lifetime_ms, int64_t now_ms) : lifetime_ms_(lifetime_ms) {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not be initialised");
  randombytes_buf(current_.data(), current_.size());
  randombytes_buf(previous_.data(), previous_.size());
  rotated_ms_ = now_ms;
}

void CookieJar::Rotate(int64_t now_ms) {
  if (now_ms - rotated_ms_ < lifetime_ms_) return;
  previous_ = current_;
  randombytes_buf(current_.data(), current_.size());
  rotated_ms_ = now_ms;
}

void CookieJar::Mac(const Key& key, int64_t issued_ms, const asio::ip::udp::endpoint& peer,
                    uint8_t out[kMacBytes]) {
  // issue time || address (16 bytes, IPv4 mapped into IPv6) || port
  uint8_t message[kTimeBytes + 16 + 2];
  for (size_t i = 0; i < kTimeBytes; ++i)
    message[i] = static_cast<uint8_t>(static_cast<uint64_t>(issued_ms) >> (8 * i));
  const asio::ip::address a = peer.address();
  const asio::ip::address_v6::bytes_type bytes =
      a.is_v6() ? a.to_v6().to_bytes()
                : asio::ip::make_address_v6(asio::ip::v4_mapped, a.to_v4()).to_bytes();
  std::memcpy(message + kTimeBytes, bytes.data(), 16);
  message[kTimeBytes + 16] = static_cast<uint8_t>(peer.port() >> 8);
  message[kTimeBytes + 17] = static_cast<uint8_t>(peer.port());
  uint8_t full[crypto_auth_hmacsha256_BYTES];
  crypto_auth_hmacsha256(full, message, sizeof message, key.data());
  std::memcpy(out, full, kMacBytes);
}

Cookie CookieJar::Make(const asio::ip::udp::endpoint& peer, int64_t now_ms) {
  Rotate(now_ms);
  Cookie c{};
  for (size_t i = 0; i < kTimeBytes; ++i)
    c[i] = static_cast<uint8_t>(static_cast<uint64_t>(now_ms) >> (8 * i));
  Mac(current_, now_ms, peer, c.data() + kTimeBytes);
  return c;
}

CookieJar::Verdict CookieJar::Check(std::span<const uint8_t> cookie,
                                    const asio::ip::udp::endpoint& peer, int64_t now_ms) {
  Rotate(now_ms);
  if (cookie.size() != kCookieBytes) return Verdict::kInvalid;
  uint64_t issued = 0;
  for (size_t i = 0; i < kTimeBytes; ++i) issued |= static_cast<uint64_t>(cookie[i]) << (8 * i);
  const auto issued_ms = static_cast<int64_t>(issued);
  bool authentic = false;
  for (const Key* key : {&current_, &previous_}) {
    uint8_t mac[kMacBytes];
    Mac(*key, issued_ms, peer, mac);
    authentic |= sodium_memcmp(mac, cookie.data() + kTimeBytes, kMacBytes) == 0;
  }
  if (!authentic) return Verdict::kInvalid;
  if (issued_ms > now_ms || now_ms - issued_ms > lifetime_ms_) return Verdict::kExpired;
  return Verdict::kValid;
}

}  // namespace hapfem::server
