#include "solver/response_cache.h"

#include <algorithm>

namespace hapfem {

ResponseCache::ResponseCache(int nodes, int capacity)
    : columns_(Eigen::MatrixXf::Zero(3 * nodes, 3 * capacity)),
      slot_of_(nodes, -1),
      owner_(capacity, -1),
      last_use_(capacity, -1) {}

int ResponseCache::Find(int local, int64_t stamp) {
  const int slot = slot_of_[local];
  if (slot >= 0) last_use_[slot] = stamp;
  return slot;
}

int ResponseCache::Insert(int local, int64_t stamp) {
  int best = -1;
  for (int s = 0; s < capacity(); ++s) {
    if (owner_[s] < 0) {
      best = s;
      break;
    }
    if (last_use_[s] < stamp && (best < 0 || last_use_[s] < last_use_[best])) best = s;
  }
  if (best < 0) return -1;
  if (owner_[best] >= 0) slot_of_[owner_[best]] = -1;
  owner_[best] = local;
  slot_of_[local] = best;
  last_use_[best] = stamp;
  return best;
}

void ResponseCache::Clear() {
  std::fill(slot_of_.begin(), slot_of_.end(), -1);
  std::fill(owner_.begin(), owner_.end(), -1);
  std::fill(last_use_.begin(), last_use_.end(), -1);
}

}  // namespace hapfem
