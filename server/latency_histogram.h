#pragma once
// A histogram of durations for the loop's metrics (tick period error, step time): 1 us buckets
// up to 20 ms and one overflow bucket, so p50/p99/p99.9 are exact to 1 us in the range that
// matters for a 1 ms tick, and the maximum is kept exactly.
//
// One writer thread (the simulation thread, or the network thread for its own) records; other
// threads read at any time: the
// buckets are relaxed atomics, so a reader sees every sample recorded before its read started
// and possibly some recorded during it. Record() is allocation-free, lock-free and constant-time.

#include <array>
#include <atomic>
#include <cstdint>

namespace hapfem::server {

class HistogramSnapshot;

class LatencyHistogram {
 public:
  static constexpr int64_t kBucketNs = 1'000;
  static constexpr int kBuckets = 20'000;  // 0 .. 20 ms; longer ones go to the overflow bucket

  /// Writer thread only. Realtime-safe.
  void Record(int64_t duration_ns);
  /// Writer thread only (or with the writer stopped).
  void Clear();

  /// Any thread.
  int64_t count() const { return count_.load(std::memory_order_relaxed); }
  int64_t max_ns() const { return max_ns_.load(std::memory_order_relaxed); }
  double sum_seconds() const { return 1e-9 * sum_ns_.load(std::memory_order_relaxed); }
  /// Smallest bucket upper bound with at least q of the samples at or below it, ns (q in
  /// [0, 1]); max_ns() for samples in the overflow bucket; 0 when empty. Any thread.
  int64_t QuantileNs(double q) const;
  /// Samples below bound_ns (a multiple of kBucketNs; from 20 ms on, every sample): a
  /// Prometheus histogram bucket's cumulative count (its `le`, to the 1 us the buckets
  /// resolve). Any thread; reads up to 20,001 buckets.
  int64_t CountAtOrBelowNs(int64_t bound_ns) const;
  /// Copies the counts (any thread; not realtime-safe: it reads 20,001 buckets).
  void CopyTo(HistogramSnapshot* out) const;

 private:
  friend class HistogramSnapshot;
  std::array<std::atomic<uint32_t>, kBuckets + 1> counts_{};
  std::atomic<int64_t> count_{0};
  std::atomic<int64_t> max_ns_{0};
  std::atomic<int64_t> sum_ns_{0};
};

/// A plain copy of a histogram's counts, for windowed figures: the samples between two copies.
class HistogramSnapshot {
 public:
  int64_t count() const { return count_; }
  /// Quantile of the samples recorded after `earlier` was copied (same rule as
  /// LatencyHistogram::QuantileNs; samples above 20 ms read as `overflow_ns`).
  int64_t QuantileSinceNs(const HistogramSnapshot& earlier, double q, int64_t overflow_ns) const;

 private:
  friend class LatencyHistogram;
  std::array<uint32_t, LatencyHistogram::kBuckets + 1> counts_{};
  int64_t count_ = 0;
};

}  // namespace hapfem::server
