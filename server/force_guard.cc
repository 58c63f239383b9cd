#include "server/force_guard.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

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
  if (!armed_) {
    small_ticks_ = force.norm() < s_.arm_below_n ? small_ticks_ + 1 : 0;
    armed_ = small_ticks_ >= s_.arm_ticks;
    if (!armed_) {
      last_safe_ = Limit(Eigen::Vector3d::Zero());
      return last_safe_;
    }
  }
  last_safe_ = Limit(force);
  return last_safe_;
}

Eigen::Vector3d ForceGuard::Missed() {
  ++stale_;
  if (stale_ <= s_.hold_ticks) return Limit(last_safe_);
  const int ramped = stale_ - s_.hold_ticks;
  const double scale = std::max(0.0, 1.0 - static_cast<double>(ramped) / s_.ramp_ticks);
  if (scale == 0.0) Disarm();  // ramped all the way down: the next fresh force arms again
  return Limit(scale * last_safe_);
}

void ForceGuard::Skipped(int64_t ticks) {
  const int64_t counted = std::min<int64_t>(ticks, s_.hold_ticks + s_.ramp_ticks + 1);
  for (int64_t k = 0; k < counted; ++k) Missed();
}

void ForceGuard::Disarm() {
  if (s_.arm_ticks == 0) return;
  armed_ = false;
  small_ticks_ = 0;
}

Eigen::Matrix3d LimitStiffness(const Eigen::Matrix3d& k, double max_n_per_m, bool* clamped) {
  if (!k.allFinite()) {
    *clamped = true;
    return Eigen::Matrix3d::Zero();
  }
  // The spectral norm from the eigenvalues of K^T K (3x3: closed form, no allocation).
  const double norm = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>()
                                    .computeDirect(k.transpose() * k, Eigen::EigenvaluesOnly)
                                    .eigenvalues()
                                    .maxCoeff());
  if (!(norm > max_n_per_m)) return k;
  *clamped = true;
  return k * (max_n_per_m / norm);
}

Eigen::Vector3d ForceGuard::RampDown() {
  stale_ = std::max(stale_, s_.hold_ticks);
  return Missed();
}

}  // namespace hapfem::server
