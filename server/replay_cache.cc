#include "server/replay_cache.h"

#include <cstring>
#include <stdexcept>

namespace hapfem::server {

ReplayCache::ReplayCache(size_t buckets) : bucket_count_(buckets) {
  if (buckets == 0 || (buckets & (buckets - 1)) != 0)
    throw std::invalid_argument("ReplayCache: the bucket count must be a power of two");
}

std::pair<uint64_t, uint64_t> ReplayCache::Split(std::span<const uint8_t> id) {
  if (id.size() < 16) throw std::invalid_argument("ReplayCache: an identifier has 16 bytes");
  uint64_t a = 0, b = 0;
  std::memcpy(&a, id.data(), 8);
  std::memcpy(&b, id.data() + 8, 8);
  return {a, b};
}

bool ReplayCache::Contains(std::span<const uint8_t> id, int64_t now_ns) const {
  const auto [a, b] = Split(id);
  if (buckets_.empty()) return false;
  for (const Entry& e : buckets_[a & (buckets_.size() - 1)])
    if (e.expires_ns > now_ns && e.a == a && e.b == b) return true;
  return false;
}

ReplayCache::Seen ReplayCache::Insert(std::span<const uint8_t> id, int64_t now_ns,
                                      int64_t expires_ns) {
  const auto [a, b] = Split(id);
  if (buckets_.empty()) buckets_.resize(bucket_count_);
  std::array<Entry, kWays>& bucket = buckets_[a & (buckets_.size() - 1)];
  Entry* free = nullptr;
  for (Entry& e : bucket) {
    if (e.expires_ns <= now_ns) {
      if (!free) free = &e;
    } else if (e.a == a && e.b == b) {
      return Seen::kSeen;
    }
  }
  if (!free) return Seen::kNoRoom;
  *free = {a, b, expires_ns};
  return Seen::kNew;
}

}  // namespace hapfem::server
