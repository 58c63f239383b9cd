#pragma once
// Percentiles of measured samples, for the client tools' reports.

#include <algorithm>
#include <cmath>
#include <vector>

namespace hapfem::client {

/// Nearest-rank percentile (q in [0, 1]) of values, sorted in place; 0 if empty.
inline double Percentile(std::vector<double>* values, double q) {
  if (values->empty()) return 0.0;
  std::sort(values->begin(), values->end());
  const size_t rank = static_cast<size_t>(std::ceil(q * values->size()));
  return (*values)[std::clamp<size_t>(rank, 1, values->size()) - 1];
}

}  // namespace hapfem::client
