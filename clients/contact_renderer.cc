#include "clients/contact_renderer.h"

#include <algorithm>

#include <Eigen/Eigenvalues>

namespace hapfem::client {
namespace {

Eigen::Vector3d FromWire(const wire::Vec3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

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
  // Unilateral: along F0 the force may shrink to zero on withdrawal, never reverse.
  const double f0 = m.force_n.norm();
  if (f0 > 0 && f.dot(m.force_n) <= 0) f.setZero();
  return f;
}

Eigen::Vector3d ContactRenderer::Render(const Eigen::Vector3d& x_m, int64_t now_ns) {
  if (!has_model_) return last_ = Eigen::Vector3d::Zero();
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
  const double n = f.norm();
  if (n > settings_.max_force_n) f *= settings_.max_force_n / n;
  if (!f.allFinite()) f.setZero();
  const Eigen::Vector3d change = f - last_;
  const double c = change.norm();
  if (c > settings_.max_change_n_per_tick)
    f = last_ + change * (settings_.max_change_n_per_tick / c);
  return last_ = f;
}

}  // namespace hapfem::client
