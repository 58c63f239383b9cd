#include "server/rate_limiter.h"

#include <sodium.h>

#include <algorithm>
#include <functional>
#include <stdexcept>

namespace hapfem::server {

void Refill(BucketLevel* level, double rate_per_s, double burst, int64_t now_ns) {
  if (level->last_ns == INT64_MIN) {
    level->tokens = burst;
  } else if (now_ns > level->last_ns) {
    level->tokens = std::min(
        burst, level->tokens + rate_per_s * 1e-9 * static_cast<double>(now_ns - level->last_ns));
  }
  level->last_ns = std::max(level->last_ns, now_ns);
}

bool TakeToken(BucketLevel* level, double rate_per_s, double burst, int64_t now_ns) {
  Refill(level, rate_per_s, burst, now_ns);
  if (level->tokens < 1.0) return false;
  level->tokens -= 1.0;
  return true;
}

SourceRateLimiter::SourceRateLimiter(double packets_per_s, double burst)
    : rate_(packets_per_s), burst_(burst) {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not be initialised");
  seed_ = randombytes_random() | (static_cast<uint64_t>(randombytes_random()) << 32);
}

bool SourceRateLimiter::Allow(const asio::ip::address& source, int64_t now_ns) {
  return AllowHash(std::hash<asio::ip::address>()(source), now_ns);
}

bool SourceRateLimiter::Allow(const asio::ip::udp::endpoint& source, int64_t now_ns) {
  return AllowHash(std::hash<asio::ip::udp::endpoint>()(source), now_ns);
}

bool SourceRateLimiter::AllowHash(uint64_t hash, int64_t now_ns) {
  // The random seed keeps a sender from choosing sources that land in a victim's slot.
  const uint64_t h = (hash ^ seed_) * 0x9E3779B97F4A7C15ull;
  return TakeToken(&levels_[h >> 52], rate_, burst_, now_ns);  // top 12 bits: 4096 slots
}

}  // namespace hapfem::server
