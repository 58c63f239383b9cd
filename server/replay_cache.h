#pragma once
// Identifiers seen recently (docs/PROTOCOL.md section 11): a sealed Hello's nonce, a cookie a
// session was opened with. Each is remembered until it expires, so that a datagram replayed
// within that time is recognised and gets no answer. A fixed table of 4-way buckets indexed by the
// identifier's first bytes: the identifiers are random (nonces, MACs), so no sender can aim at a
// bucket. The table is allocated on the first Insert (a server that never sees a sealed Hello never
// holds it). Network thread only.

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace hapfem::server {

class ReplayCache {
 public:
  /// @param buckets a power of two; it holds 4 x buckets identifiers.
  explicit ReplayCache(size_t buckets = 8192);

  enum class Seen {
    kNew,     // remembered from now on
    kSeen,    // remembered already, not yet expired: a replay
    kNoRoom,  // its bucket is full of unexpired ones: refuse it (the sender retries)
  };
  /// Looks `id` (at least 16 bytes; the first 16 count) up and, if new, remembers it until
  /// expires_ns.
  Seen Insert(std::span<const uint8_t> id, int64_t now_ns, int64_t expires_ns);
  /// Whether `id` is remembered and not yet expired (nothing is remembered).
  bool Contains(std::span<const uint8_t> id, int64_t now_ns) const;

 private:
  struct Entry {
    uint64_t a = 0, b = 0;
    int64_t expires_ns = INT64_MIN;
  };
  static constexpr size_t kWays = 4;
  static std::pair<uint64_t, uint64_t> Split(std::span<const uint8_t> id);
  size_t bucket_count_;
  std::vector<std::array<Entry, kWays>> buckets_;  // empty until the first Insert
};

}  // namespace hapfem::server
