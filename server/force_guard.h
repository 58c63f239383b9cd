#pragma once
// What the haptic device is sent (docs/RELIABILITY.md): a missed tick repeats the last
// safe force for up to `hold_ticks`, then the force ramps linearly to zero over `ramp_ticks`;
// a non-finite force is replaced by zero at once (and the ramp state reset); magnitude and
// per-tick change are clamped. A guard starts disarmed and sends zero until the computed force
// has stayed below `arm_below_n` for `arm_ticks` ticks in a row, so that a probe that connects
// (or comes back after a ramp to zero) inside the body feels no jump. Realtime-safe.

#include <cstdint>

#include <Eigen/Core>

namespace hapfem::server {

struct ForceGuardSettings {
  int hold_ticks = 5;         // missed ticks that repeat the last force
  int ramp_ticks = 50;        // then the ticks over which it ramps to zero
  double max_force_n = 10.0;  // magnitude clamp (the device's limit, from its hello)
  double max_change_n = 1.0;  // slew clamp per tick
  double arm_below_n = 0.2;   // the force must be below this to arm the guard
  int arm_ticks = 10;         // for this many ticks in a row (0: armed from the start)
};

/// K scaled down to a spectral norm of at most `max_n_per_m` (the device's limit). Sets
/// *clamped when it scaled.
Eigen::Matrix3d LimitStiffness(const Eigen::Matrix3d& k, double max_n_per_m, bool* clamped);

class ForceGuard {
 public:
  explicit ForceGuard(const ForceGuardSettings& settings = {}) : s_(settings) {}

  /// A tick ran and computed `force`. @returns the force to send.
  Eigen::Vector3d Fresh(const Eigen::Vector3d& force);
  /// A tick was missed (or its result is unusable). @returns the force to send.
  Eigen::Vector3d Missed();
  /// Ticks the loop skipped, each a missed tick, so that the hold and the ramps last as long in
  /// time whatever the load. Bounded work: past the hold and the ramp the force is zero anyway.
  void Skipped(int64_t ticks);
  /// Shutting down or leaving: no hold, the ramp to zero from where it is now. @returns the
  /// force to send.
  Eigen::Vector3d RampDown();

  const ForceGuardSettings& settings() const { return s_; }
  /// Ticks since the last fresh force.
  int stale_ticks() const { return stale_; }
  /// False while the guard waits for a small force (it sends zero meanwhile).
  bool armed() const { return armed_; }
  /// Waits for a small force again (the body was reset under the probe); the force sent slews
  /// down to zero meanwhile.
  void Disarm();

 private:
  Eigen::Vector3d Limit(const Eigen::Vector3d& wanted);

  ForceGuardSettings s_;
  Eigen::Vector3d last_safe_ = Eigen::Vector3d::Zero();  // last fresh force, limited
  Eigen::Vector3d sent_ = Eigen::Vector3d::Zero();
  int stale_ = 0;
  bool armed_ = s_.arm_ticks == 0;
  int small_ticks_ = 0;  // consecutive fresh forces below arm_below_n while disarmed
};

}  // namespace hapfem::server
