#pragma once
// Stateless handshake cookies (docs/PROTOCOL.md section 5, docs/RELIABILITY.md): a cookie is
//   issue time (8 bytes, ms, little-endian) || HMAC-SHA-256(key, issue time || address || port)
// truncated to 24 bytes, 32 bytes in all. The server keeps no per-address state before the
// cookie comes back: checking it needs only the key. The key rotates every lifetime; cookies
// of the previous key stay valid until they expire. Keys come from the OS's random source
// (libsodium), so cookies do not survive a restart.
//
// Network thread only.

#include <array>
#include <cstdint>
#include <span>

#include <asio/ip/udp.hpp>

namespace hapfem::server {

inline constexpr size_t kCookieBytes = 32;
using Cookie = std::array<uint8_t, kCookieBytes>;
/// A cookie is its issue time (ms, little-endian) and then a MAC.
inline constexpr size_t kCookieTimeBytes = 8;
/// The cookie's MAC part: random to anyone without the key (what a cache of cookies keys on).
inline std::span<const uint8_t> CookieMac(const Cookie& cookie) {
  return std::span<const uint8_t>(cookie).subspan(kCookieTimeBytes);
}

class CookieJar {
 public:
  /// @param lifetime_ms > 0. @param now_ms the caller's clock (monotonic, ms).
  /// @throws std::runtime_error if libsodium cannot initialise.
  CookieJar(int64_t lifetime_ms, int64_t now_ms);

  Cookie Make(const asio::ip::udp::endpoint& peer, int64_t now_ms);

  enum class Verdict { kValid, kInvalid, kExpired };
  Verdict Check(std::span<const uint8_t> cookie, const asio::ip::udp::endpoint& peer,
                int64_t now_ms);

  int64_t lifetime_ms() const { return lifetime_ms_; }

 private:
  using Key = std::array<uint8_t, 32>;
  void Rotate(int64_t now_ms);
  static void Mac(const Key& key, int64_t issued_ms, const asio::ip::udp::endpoint& peer,
                  uint8_t out[24]);

  int64_t lifetime_ms_;
  int64_t rotated_ms_ = 0;
  Key current_{}, previous_{};
};

}  // namespace hapfem::server
