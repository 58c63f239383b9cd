#pragma once
// Token buckets for the server's caps (docs/RELIABILITY.md): over a cap, drop and count, never
// queue. SourceRateLimiter keeps one bucket per slot of a fixed table indexed by a keyed hash of
// the source address (or address and port), so it holds no per-address state and a flood from many
// addresses cannot grow it (addresses that collide share a bucket). Network thread only.

#include <array>
#include <cstdint>

#include <asio/ip/address.hpp>
#include <asio/ip/udp.hpp>

namespace hapfem::server {

/// A bucket's level; the rate and size are its owner's.
struct BucketLevel {
  double tokens = 0;            // may be below zero for a ByteBudget
  int64_t last_ns = INT64_MIN;  // never used: full
};
/// Refills `level` at rate_per_s up to burst (a level never used is full).
void Refill(BucketLevel* level, double rate_per_s, double burst, int64_t now_ns);
/// Refills `level` and takes one token if there is one.
bool TakeToken(BucketLevel* level, double rate_per_s, double burst, int64_t now_ns);

class TokenBucket {
 public:
  /// @param rate_per_s tokens added per second; @param burst the most it holds (starts full).
  TokenBucket(double rate_per_s, double burst) : rate_(rate_per_s), burst_(burst) {}
  bool TryTake(int64_t now_ns) { return TakeToken(&level_, rate_, burst_, now_ns); }

 private:
  double rate_, burst_;
  BucketLevel level_;
};

/// A byte budget checked before a datagram is sent and charged with what was sent, so it may go
/// below zero by the last datagram; it refills at rate_per_s up to burst (and starts full).
class ByteBudget {
 public:
  bool HasRoom(double rate_per_s, double burst, int64_t now_ns) {
    Refill(&level_, rate_per_s, burst, now_ns);
    return level_.tokens > 0;
  }
  void Spend(uint64_t bytes) { level_.tokens -= static_cast<double>(bytes); }

 private:
  BucketLevel level_;  // in bytes
};

class SourceRateLimiter {
 public:
  static constexpr size_t kSlots = 4096;
  SourceRateLimiter(double packets_per_s, double burst);
  bool Allow(const asio::ip::address& source, int64_t now_ns);
  /// Keyed by address and port: each socket its own bucket.
  bool Allow(const asio::ip::udp::endpoint& source, int64_t now_ns);

 private:
  bool AllowHash(uint64_t hash, int64_t now_ns);
  double rate_, burst_;
  std::array<BucketLevel, kSlots> levels_;
  uint64_t seed_;
};

}  // namespace hapfem::server
