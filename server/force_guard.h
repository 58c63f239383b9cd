#pragma once
// What the haptic device is sent when the simulation cannot give a fresh force (DESIGN.md §6
// "force safety"): a missed tick repeats the last safe force for up to `hold_ticks`, then the
// force ramps linearly to zero over `ramp_ticks`; a non-finite force is replaced by zero at
// once (and the ramp state reset); magnitude and per-tick change are clamped. Realtime-safe.

#include <cstdint>

#include <Eigen/Core>

namespace hapfem::server {

struct ForceGuardSettings {
  int hold_ticks = 5;         // missed ticks that repeat the last force
  int ramp_ticks = 50;        // then the ticks over which it ramps to zero
  double max_force_n = 10.0;  // magnitude clamp (the device's limit, from its hello)
  double max_change_n = 1.0;  // slew clamp per tick
};

class ForceGuard {
 public:
  explicit ForceGuard(const ForceGuardSettings& settings = {}) : s_(settings) {}

  /// A tick ran and computed `force`. @returns the force to send.
  Eigen::Vector3d Fresh(const Eigen::Vector3d& force);
  /// A tick was missed (or its result is unusable). @returns the force to send.
  Eigen::Vector3d Missed();
  /// Shutting down or leaving: no hold, the ramp to zero from where it is now. @returns the
  /// force to send.
  Eigen::Vector3d RampDown();

  const ForceGuardSettings& settings() const { return s_; }
  /// Ticks since the last fresh force.
  int stale_ticks() const { return stale_; }

 private:
  Eigen::Vector3d Limit(const Eigen::Vector3d& wanted);

  ForceGuardSettings s_;
  Eigen::Vector3d last_safe_ = Eigen::Vector3d::Zero();  // last fresh force, limited
  Eigen::Vector3d sent_ = Eigen::Vector3d::Zero();
  int stale_ = 0;
};

}  // namespace hapfem::server
