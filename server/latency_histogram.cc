#include "server/latency_histogram.h"

#include <algorithm>
#include <cmath>

namespace hapfem::server {

void LatencyHistogram::Record(int64_t duration_ns) {
  const int64_t d = std::max<int64_t>(0, duration_ns);
  ++counts_[static_cast<size_t>(std::min<int64_t>(d / kBucketNs, kBuckets))];
  ++count_;
  max_ns_ = std::max(max_ns_, d);
}

void LatencyHistogram::Clear() {
  counts_.fill(0);
  count_ = 0;
  max_ns_ = 0;
}

int64_t LatencyHistogram::QuantileNs(double q) const {
  if (count_ == 0) return 0;
  const int64_t rank = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(q * count_)));
  int64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += counts_[b];
    if (seen >= rank) return std::min(max_ns_, (b + 1) * kBucketNs);
  }
  return max_ns_;
}

}  // namespace hapfem::server
