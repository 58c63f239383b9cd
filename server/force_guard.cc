#include "server/force_guard.h"

#include <algorithm>

namespace hapfem::server {

Eigen::Vector3d ForceGuard::Limit(const Eigen::Vector3d& wanted) {
  Eigen::Vector3d f = wanted;
  const double norm = f.norm();
  if (norm > s_.max_force_n) f *= s_.max_force_n / norm;
  const Eigen::Vector3d change = f - sent_;
  const double step = change.norm();
  if (step > s_.max_change_n) f = sent_ + change * (s_.max_change_n / step);
  sent_ = f;
  return f;
}

Eigen::Vector3d ForceGuard::Fresh(const Eigen::Vector3d& force) {
  if (!force.allFinite()) {
    // Zero in the same tick, without the slew limit: a NaN is a fault, not a force.
    last_safe_ = sent_ = Eigen::Vector3d::Zero();
    stale_ = 0;
    return sent_;
  }
  stale_ = 0;
  last_safe_ = Limit(force);
  return last_safe_;
}

Eigen::Vector3d ForceGuard::Missed() {
  ++stale_;
  if (stale_ <= s_.hold_ticks) return Limit(last_safe_);
  const int ramped = stale_ - s_.hold_ticks;
  const double scale = std::max(0.0, 1.0 - static_cast<double>(ramped) / s_.ramp_ticks);
  return Limit(scale * last_safe_);
}

Eigen::Vector3d ForceGuard::RampDown() {
  stale_ = std::max(stale_, s_.hold_ticks);
  return Missed();
}

}  // namespace hapfem::server
