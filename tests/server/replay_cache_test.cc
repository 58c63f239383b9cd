// ReplayCache on simulated time: each identifier is new once, a replay within its time is
// seen, it is forgotten once expired, and a full bucket refuses rather than forgets.
#include "server/replay_cache.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>

namespace hapfem::server {
namespace {

std::array<uint8_t, 24> Id(uint64_t low, uint64_t high) {
  std::array<uint8_t, 24> id{};
  for (int i = 0; i < 8; ++i) {
    id[i] = static_cast<uint8_t>(low >> (8 * i));
    id[8 + i] = static_cast<uint8_t>(high >> (8 * i));
  }
  return id;
}

TEST(ReplayCacheTest, AnIdentifierIsNewOnceAndSeenUntilItExpires) {
  ReplayCache cache(16);
  EXPECT_EQ(cache.Insert(Id(1, 2), 0, 100), ReplayCache::Seen::kNew);
  EXPECT_TRUE(cache.Contains(Id(1, 2), 50));
  EXPECT_EQ(cache.Insert(Id(1, 2), 99, 200), ReplayCache::Seen::kSeen);
  EXPECT_EQ(cache.Insert(Id(1, 3), 10, 100), ReplayCache::Seen::kNew);  // same bucket, other id
  EXPECT_FALSE(cache.Contains(Id(1, 2), 100));                          // expired
  EXPECT_EQ(cache.Insert(Id(1, 2), 100, 200), ReplayCache::Seen::kNew);
}

TEST(ReplayCacheTest, AFullBucketRefusesRatherThanForgets) {
  ReplayCache cache(16);
  for (uint64_t k = 0; k < 4; ++k)  // bucket 5: low bits of the first 8 bytes
    EXPECT_EQ(cache.Insert(Id(5 + 16 * k, k), 0, 1000), ReplayCache::Seen::kNew);
  EXPECT_EQ(cache.Insert(Id(5 + 16 * 4, 4), 1, 1000), ReplayCache::Seen::kNoRoom);
  for (uint64_t k = 0; k < 4; ++k) EXPECT_TRUE(cache.Contains(Id(5 + 16 * k, k), 2));
  EXPECT_EQ(cache.Insert(Id(5 + 16 * 4, 4), 1000, 2000), ReplayCache::Seen::kNew);  // room again
}

}  // namespace
}  // namespace hapfem::server
