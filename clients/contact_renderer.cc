#include "clients/contact_renderer.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "clients/wire_eigen.h"

namespace hapfem::client {
namespace {

// Below this stiffness along its force a model is a force without a spring: it stores nothing.
constexpr double kSpringlessN_per_m = 1.0;

}  // namespace

LocalContactModel ToLocalModel(const protocol::ContactModel& model, int64_t expires_ns) {
  LocalContactModel m;
  m.x0_m = FromWire(model.pose.position_m());
  m.force_n = FromWire(model.force_n);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m.stiffness_n_per_m(r, c) = model.stiffness_n_per_m.m()->Get(3 * r + c);
  m.validity_radius_m = model.validity_radius_m;
  m.expires_ns = expires_ns;
  m.bilateral = (model.flags & static_cast<uint32_t>(wire::ContactFlags::Grasping)) != 0;
  return m;
}

ContactRenderer::ContactRenderer(const RendererSettings& settings) : settings_(settings) {
  settings_.crossfade_ticks = std::max(1, settings_.crossfade_ticks);
  settings_.ramp_ticks = std::max(1, settings_.ramp_ticks);
}

void ContactRenderer::SetModel(const LocalContactModel& model) {
  LocalContactModel m = model;
  if (!m.force_n.allFinite() || !m.stiffness_n_per_m.allFinite() || !m.x0_m.allFinite()) {
    m.force_n.setZero();
    m.stiffness_n_per_m.setZero();
  }
  // K scaled to the device's limit (spectral norm, closed form for 3x3).
  const double norm =
      std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>()
                    .computeDirect(m.stiffness_n_per_m.transpose() * m.stiffness_n_per_m,
                                   Eigen::EigenvaluesOnly)
                    .eigenvalues()
                    .maxCoeff());
  if (norm > settings_.max_stiffness_n_per_m)
    m.stiffness_n_per_m *= settings_.max_stiffness_n_per_m / norm;
  // The fade starts from what was rendered: an expired model only with what is left of it.
  previous_scale_ = has_model_ ? RampFactor() : 1.0;
  previous_ = has_model_ ? current_ : m;
  current_ = m;
  has_model_ = true;
  fade_tick_ = 0;
  expired_ticks_ = 0;
}

double ContactRenderer::RampFactor() const {
  return std::max(0.0, 1.0 - static_cast<double>(expired_ticks_) / settings_.ramp_ticks);
}

Eigen::Vector3d ContactRenderer::Evaluate(const LocalContactModel& m,
                                          const Eigen::Vector3d& x) const {
  Eigen::Vector3d dx = x - m.x0_m;
  const double r = dx.norm();
  if (r > m.validity_radius_m) dx *= (r > 0 ? m.validity_radius_m / r : 0.0);
  Eigen::Vector3d f = m.force_n;
  if (settings_.use_stiffness) f.noalias() += m.stiffness_n_per_m * dx;
  // Unilateral: along F0 the force may shrink to zero on withdrawal, never reverse; a grasp
  // holds both ways.
  const double f0 = m.force_n.norm();
  if (!m.bilateral && f0 > 0 && f.dot(m.force_n) <= 0) f.setZero();
  return f;
}

Eigen::Vector3d ContactRenderer::ModelForce(const Eigen::Vector3d& x_m, int64_t now_ns) {
  if (!has_model_) return Eigen::Vector3d::Zero();
  Eigen::Vector3d f = Evaluate(current_, x_m);
  if (fade_tick_ < settings_.crossfade_ticks) {
    const double a = static_cast<double>(fade_tick_ + 1) / settings_.crossfade_ticks;
    f = a * f + (1.0 - a) * previous_scale_ * Evaluate(previous_, x_m);
    ++fade_tick_;
  }
  if (now_ns >= current_.expires_ns) {
    ++expired_ticks_;
    f *= RampFactor();
  }
  return f;
}

Eigen::Vector3d ContactRenderer::ClampedToTheDevice(const Eigen::Vector3d& force_n) const {
  if (!force_n.allFinite()) return Eigen::Vector3d::Zero();
  const double n = force_n.norm();
  return n > settings_.max_force_n ? Eigen::Vector3d(force_n * (settings_.max_force_n / n))
                                   : force_n;
}

double ContactRenderer::StoredEnergy(const Eigen::Vector3d& force_n) const {
  // The rendering as a spring along its force, k_n = -f^T K f / |f|^2, saturating at the
  // device's force limit F_max: |F|^2 / (2 k_n) up to it, F_max / k_n per newton beyond.
  const double f2 = force_n.squaredNorm();
  if (f2 <= 0) return 0.0;
  const double k_n = -force_n.dot(current_.stiffness_n_per_m * force_n) / f2;
  if (k_n <= kSpringlessN_per_m) return 0.0;
  const double f = std::sqrt(f2), held = std::min(f, settings_.max_force_n);
  return (0.5 * held * held + settings_.max_force_n * (f - held)) / k_n;
}

Eigen::Vector3d ContactRenderer::PassivityDamping(const Eigen::Vector3d& x_m, int64_t now_ns,
                                                  double deficit_j) const {
  const Eigen::Vector3d dx = x_m - last_x_;
  // A servo loop catching up after a late tick runs its ticks back to back: the velocity is
  // taken over at least one nominal period.
  const double dt_s = std::max((now_ns - last_ns_) * 1e-9, settings_.servo_period_s);
  const double dx2 = dx.squaredNorm();
  if (!has_position_ || dx2 <= 0 || deficit_j <= 0) return Eigen::Vector3d::Zero();
  // A damper -alpha v that takes the deficit out over the next tick if the device repeats its
  // last move: alpha v . dx = deficit.
  const double alpha = std::min(settings_.max_damping_n_s_per_m, deficit_j * dt_s / dx2);
  return -alpha * dx / dt_s;
}

Eigen::Vector3d ContactRenderer::Render(const Eigen::Vector3d& x_m, int64_t now_ns) {
  // The passivity observer: the force held since the last tick worked along the move since.
  if (has_position_ && x_m.allFinite()) {
    const Eigen::Vector3d dx = x_m - last_x_;
    observed_energy_j_ -= last_.dot(dx);
    dissipated_energy_j_ -= last_damping_.dot(dx);
  }
  const Eigen::Vector3d model = ModelForce(x_m, now_ns);
  Eigen::Vector3d f = ClampedToTheDevice(model);
  // The rendering may give back what is stored in its spring, no more: a surplus (what the
  // body dissipated) is forgotten over surplus_memory_s, not kept to be spent on a later
  // oscillation; a deficit (what the delay and the zero-order hold generated) is taken out.
  // Held at the force limit, the spring still stores what the hand does against it.
  const double stored_j = StoredEnergy(model);
  if (model.norm() <= settings_.max_force_n && observed_energy_j_ > stored_j) {
    const double dt_s = has_position_ ? std::max((now_ns - last_ns_) * 1e-9, 0.0) : 0.0;
    observed_energy_j_ =
        stored_j + (observed_energy_j_ - stored_j) * std::exp(-dt_s / settings_.surplus_memory_s);
  }
  Eigen::Vector3d damping = Eigen::Vector3d::Zero();
  if (settings_.passivity_control && x_m.allFinite()) {
    double deficit_j = stored_j - observed_energy_j_;
    damping = PassivityDamping(x_m, now_ns, deficit_j);
    // What the damper, held within the device's limit, cannot take out, the spring gives up:
    // its force is scaled so that it stores no more than it was given.
    const Eigen::Vector3d dx = x_m - last_x_;
    deficit_j += damping.dot(dx);
    if (deficit_j > 0 && stored_j > 0)
      f *= std::sqrt(std::max(0.0, stored_j - deficit_j) / stored_j);
  }
  f = ClampedToTheDevice(f + damping);
  const Eigen::Vector3d change = f - last_;
  const double c = change.norm();
  if (c > settings_.max_change_n_per_tick)
    f = last_ + change * (settings_.max_change_n_per_tick / c);
  if (x_m.allFinite()) {
    last_x_ = x_m;
    last_ns_ = now_ns;
    has_position_ = true;
  }
  last_damping_ = damping;
  return last_ = f;
}

}  // namespace hapfem::client
