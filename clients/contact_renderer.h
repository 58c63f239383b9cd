#pragma once
// The device side of the haptic contract (docs/HAPTICS.md, docs/PROTOCOL.md "The haptic
// contract"): a servo loop next to the motors, at 1 kHz or more, renders the force from the
// newest local contact model the server sent, not from the network:
//   F(x) = F0 + K (x - x0),   dx = x - x0 held within the model's validity radius,
// never pulling the hand into the surface (the model's force may shrink to zero on withdrawal,
// never reverse; but while the tool grasps the surface, which may pull and push), cross-fading from
// the previous model over a few servo ticks, ramping to zero when the newest model expires, and
// clamped to the device's limits. The motion during the round trip is already in x - x0: that is
// the delay compensation. What the delay and the servo's zero-order hold still make active, a
// time-domain passivity controller takes out (Hannaford and Ryu, "Time-domain passivity control of
// haptic interfaces"): a passivity observer sums the energy the hand has put into the rendering,
// and while that sum would go below zero a variable damper, within the device's damping limit,
// dissipates the deficit. Realtime-safe: the renderer allocates nothing.

#include <cstdint>

#include <Eigen/Core>

#include "protocol/messages.h"

namespace hapfem::client {

/// What the renderer needs of a ContactModel, in the device's frame and clock.
struct LocalContactModel {
  Eigen::Vector3d x0_m = Eigen::Vector3d::Zero();               // the pose it was computed at
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();            // F0, on the device
  Eigen::Matrix3d stiffness_n_per_m = Eigen::Matrix3d::Zero();  // K = dF/dx
  double validity_radius_m = 0.0;
  int64_t expires_ns = 0;  // on the device's clock
  bool bilateral = false;  // a grasp (ContactFlags::Grasping): the force may pull and push
};

/// A ContactModel as the renderer takes it. @param expires_ns its expiry on the local clock:
/// the model's envelope send time mapped to the local clock plus `valid_for_ns`.
LocalContactModel ToLocalModel(const protocol::ContactModel& model, int64_t expires_ns);

struct RendererSettings {
  int crossfade_ticks = 4;               // servo ticks over which a new model takes over, >= 1
  int ramp_ticks = 50;                   // servo ticks from expiry to zero force, >= 1
  double max_force_n = 3.3;              // the device's limit
  double max_stiffness_n_per_m = 400.0;  // the device's limit (K is scaled down to it)
  // Slew clamp per servo tick, N: the server clamps what it sends, this clamps what reaches the
  // motors, whatever arrived (a corrupted datagram that still decoded, a bad driver reading).
  double max_change_n_per_tick = 1.0;
  bool use_stiffness = true;           // false: render F0 alone (a zero-order hold)
  bool passivity_control = true;       // the observer and its damper (false: the model alone)
  double max_damping_n_s_per_m = 2.0;  // the device's limit, the damper's ceiling
  double servo_period_s = 1e-3;        // nominal: the shortest the damper's velocity is over
  double surplus_memory_s = 0.05;      // how long the observer keeps energy beyond the spring's
};

class ContactRenderer {
 public:
  explicit ContactRenderer(const RendererSettings& settings);

  /// A newer model arrived (call from the servo thread, or hand it over without locks).
  void SetModel(const LocalContactModel& model);
  /// One servo tick: the force to command at device position `x_m`, local time `now_ns`; it is
  /// held until the next call, whose position closes the observer's account of it.
  Eigen::Vector3d Render(const Eigen::Vector3d& x_m, int64_t now_ns);

  const RendererSettings& settings() const { return settings_; }
  bool has_model() const { return has_model_; }
  /// The passivity observer: the energy the hand has put into the rendering since the force
  /// was last zero, J (a passive rendering keeps it >= 0).
  double observed_energy_j() const { return observed_energy_j_; }
  /// What the passivity controller's damper has taken out in all, J (>= 0).
  double dissipated_energy_j() const { return dissipated_energy_j_; }

 private:
  Eigen::Vector3d Evaluate(const LocalContactModel& model, const Eigen::Vector3d& x) const;
  double RampFactor() const;  // what is left of the current model after its expiry, 1..0
  Eigen::Vector3d ModelForce(const Eigen::Vector3d& x_m, int64_t now_ns);
  Eigen::Vector3d ClampedToTheDevice(const Eigen::Vector3d& force_n) const;  // its force limit
  double StoredEnergy(const Eigen::Vector3d& force_n) const;
  Eigen::Vector3d PassivityDamping(const Eigen::Vector3d& x_m, int64_t now_ns,
                                   double deficit_j) const;

  RendererSettings settings_;
  LocalContactModel current_, previous_;
  bool has_model_ = false;
  int fade_tick_ = 0;            // servo ticks since the current model arrived
  int expired_ticks_ = 0;        // servo ticks since the current model expired
  double previous_scale_ = 1.0;  // the previous model's ramp factor when it was replaced
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();          // the force commanded at the last tick
  Eigen::Vector3d last_damping_ = Eigen::Vector3d::Zero();  // the damper's part of it
  Eigen::Vector3d last_x_ = Eigen::Vector3d::Zero();
  int64_t last_ns_ = 0;
  bool has_position_ = false;
  double observed_energy_j_ = 0.0, dissipated_energy_j_ = 0.0;
};

}  // namespace hapfem::client
