#include "server/latency_histogram.h"

#include <algorithm>
#include <cmath>

namespace hapfem::server {
namespace {

// The quantile rule of both classes: count(b) gives bucket b's samples, total their sum.
template <typename CountOf>
int64_t Quantile(const CountOf& count_of, int64_t total, double q, int64_t max_ns) {
  if (total <= 0) return 0;
  const int64_t rank = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(q * total)));
  int64_t seen = 0;
  for (int b = 0; b < LatencyHistogram::kBuckets; ++b) {
    seen += count_of(b);
    if (seen >= rank) return std::min(max_ns, (b + 1) * LatencyHistogram::kBucketNs);
  }
  return max_ns;
}

}  // namespace

void LatencyHistogram::Record(int64_t duration_ns) {
  const int64_t d = std::max<int64_t>(0, duration_ns);
  // Single writer: load + store is enough (no read-modify-write instruction needed).
  std::atomic<uint32_t>& bucket =
      counts_[static_cast<size_t>(std::min<int64_t>(d / kBucketNs, kBuckets))];
  bucket.store(bucket.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  sum_ns_.store(sum_ns_.load(std::memory_order_relaxed) + d, std::memory_order_relaxed);
  if (d > max_ns_.load(std::memory_order_relaxed)) max_ns_.store(d, std::memory_order_relaxed);
}

void LatencyHistogram::Clear() {
  for (std::atomic<uint32_t>& c : counts_) c.store(0, std::memory_order_relaxed);
  count_.store(0, std::memory_order_relaxed);
  max_ns_.store(0, std::memory_order_relaxed);
  sum_ns_.store(0, std::memory_order_relaxed);
}

int64_t LatencyHistogram::QuantileNs(double q) const {
  const auto count_of = [this](int b) {
    return static_cast<int64_t>(counts_[b].load(std::memory_order_relaxed));
  };
  return Quantile(count_of, count(), q, max_ns());
}

int64_t LatencyHistogram::CountAtOrBelowNs(int64_t bound_ns) const {
  if (bound_ns >= kBuckets * kBucketNs) return count();
  int64_t total = 0;
  // Bucket b holds [b, b + 1) us: those below bound_ns are the first bound / kBucketNs.
  for (int64_t b = 0; b < bound_ns / kBucketNs; ++b)
    total += counts_[static_cast<size_t>(b)].load(std::memory_order_relaxed);
  return total;
}

void LatencyHistogram::CopyTo(HistogramSnapshot* out) const {
  int64_t total = 0;
  for (size_t b = 0; b < counts_.size(); ++b) {
    out->counts_[b] = counts_[b].load(std::memory_order_relaxed);
    total += out->counts_[b];
  }
  out->count_ = total;
}

int64_t HistogramSnapshot::QuantileSinceNs(const HistogramSnapshot& earlier, double q,
                                           int64_t overflow_ns) const {
  const auto count_of = [&](int b) {
    return static_cast<int64_t>(counts_[b]) - static_cast<int64_t>(earlier.counts_[b]);
  };
  return Quantile(count_of, count_ - earlier.count_, q, overflow_ns);
}

}  // namespace hapfem::server
