#pragma once
// A histogram of durations for the loop's metrics (tick period error, step time): 1 us buckets
// up to 20 ms and one overflow bucket, so p50/p99/p99.9 are exact to 1 us in the range that
// matters for a 1 ms tick, and the maximum is kept exactly. Record() is allocation-free and
// constant-time (the simulation thread calls it every tick).

#include <array>
#include <cstdint>

namespace hapfem::server {

class LatencyHistogram {
 public:
  static constexpr int64_t kBucketNs = 1'000;
  static constexpr int kBuckets = 20'000;  // 0 .. 20 ms; longer ones go to the overflow bucket

  void Record(int64_t duration_ns);
  void Clear();

  int64_t count() const { return count_; }
  int64_t max_ns() const { return max_ns_; }
  /// Smallest bucket upper bound with at least q of the samples at or below it, ns (q in
  /// [0, 1]); max_ns() for samples in the overflow bucket; 0 when empty.
  int64_t QuantileNs(double q) const;

 private:
  std::array<uint32_t, kBuckets + 1> counts_{};
  int64_t count_ = 0;
  int64_t max_ns_ = 0;
};

}  // namespace hapfem::server
