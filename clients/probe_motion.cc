#include "clients/probe_motion.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace hapfem::client {

MotionSettings DeviceHandPoke() {
  MotionSettings m;
  m.kind = "poke";
  m.centre_m = {0.1, 0.0, 0.08};
  m.depth_m = 0.03;
  m.period_s = 3.0;
  return m;
}

std::optional<Eigen::Vector3d> ParsePoint(const std::string& text) {
  double x, y, z;
  char rest;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &rest) != 3) return std::nullopt;
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return std::nullopt;
  return Eigen::Vector3d(x, y, z);
}

ProbeMotion::ProbeMotion(const MotionSettings& settings)
    : s_(settings), random_(settings.seed), walk_(settings.centre_m), walk_velocity_(0, 0, 0) {
  const std::string& k = s_.kind;
  if (k != "static" && k != "poke" && k != "circle" && k != "walk" && k != "replay")
    throw std::runtime_error("motion '" + k + "': must be static, poke, circle, walk or replay");
  if (!(s_.period_s > 0)) throw std::runtime_error("motion period must be > 0 s");
  if (k != "replay") return;
  std::ifstream in(s_.replay_file);
  if (!in) throw std::runtime_error(s_.replay_file + ": cannot be read");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    double t, x, y, z;
    if (!(fields >> t)) continue;  // blank or comment
    if (!(fields >> x >> y >> z) || !std::isfinite(t) || !std::isfinite(x) || !std::isfinite(y) ||
        !std::isfinite(z) || (!times_.empty() && t <= times_.back()))
      throw std::runtime_error(s_.replay_file + ":" + std::to_string(number) +
                               ": must be 't_s x_m y_m z_m' with t increasing");
    times_.push_back(t);
    points_.emplace_back(x, y, z);
  }
  if (times_.empty()) throw std::runtime_error(s_.replay_file + ": holds no pose");
}

Eigen::Vector3d ProbeMotion::At(double t_s) {
  const Eigen::Vector3d& c = s_.centre_m;
  const double phase = 2 * std::numbers::pi * t_s / s_.period_s;
  if (s_.kind == "static") return c;
  if (s_.kind == "poke") return c - Eigen::Vector3d(0, 0, s_.depth_m * 0.5 * (1 - std::cos(phase)));
  if (s_.kind == "circle")
    return c + Eigen::Vector3d(s_.radius_m * std::cos(phase), s_.radius_m * std::sin(phase),
                               -s_.depth_m);
  if (s_.kind == "walk") {
    // A velocity that turns at random (an Ornstein-Uhlenbeck process), reflected at the box.
    std::normal_distribution<double> turn(0.0, 1.0);
    while (walk_t_ < t_s) {
      const double dt = std::min(1e-3, t_s - walk_t_);
      for (int i = 0; i < 3; ++i)
        walk_velocity_[i] += -walk_velocity_[i] * dt / 0.2 +
                             s_.speed_m_per_s * std::sqrt(2 * dt / 0.2) * turn(random_);
      walk_ += walk_velocity_ * dt;
      const double lo[3] = {c.x() - s_.radius_m, c.y() - s_.radius_m, c.z() - s_.depth_m};
      const double hi[3] = {c.x() + s_.radius_m, c.y() + s_.radius_m, c.z()};
      for (int i = 0; i < 3; ++i) {
        if (walk_[i] < lo[i]) walk_[i] = 2 * lo[i] - walk_[i], walk_velocity_[i] *= -1;
        if (walk_[i] > hi[i]) walk_[i] = 2 * hi[i] - walk_[i], walk_velocity_[i] *= -1;
      }
      walk_t_ += dt;
    }
    return walk_;
  }
  // replay, looped over the file's span
  const double span = times_.back() - times_.front();
  double t = times_.front() + (span > 0 ? std::fmod(t_s, span) : 0.0);
  size_t i = 1;
  while (i < times_.size() && times_[i] < t) ++i;
  if (i >= times_.size()) return points_.back();
  const double w = (t - times_[i - 1]) / (times_[i] - times_[i - 1]);
  return (1 - w) * points_[i - 1] + w * points_[i];
}

}  // namespace hapfem::client
