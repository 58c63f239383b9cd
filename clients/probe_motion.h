#pragma once
// Scripted probe motions for hapfem-load and hapfem-device (docs/CLIENTS.md): where the probe
// is at time t, m, world frame.
//   static   at the centre
//   poke     down from the centre by `depth` and back, once per `period`
//   circle   a circle of `radius` about the centre, `depth` below it, once per `period`
//   walk     a random walk (seeded) in a box of `radius` about the centre (x, y) and from the
//            centre down to `depth` (z), at `speed`
//   replay   a pose file: lines "t_s x_m y_m z_m" ('#' starts a comment), linear between
//            lines, looped
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace hapfem::client {

struct MotionSettings {
  std::string kind = "poke";  // static, poke, circle, walk, replay
  Eigen::Vector3d centre_m{0.2, 0.0, 0.07};
  double depth_m = 0.01;
  double radius_m = 0.03;
  double period_s = 2.0;
  double speed_m_per_s = 0.05;
  std::string replay_file;
  uint32_t seed = 1;
};

/// The hand hapfem-device's simulated devices follow by default: a poke from 8 cm down to 5 cm
/// above x = 0.1 m on the default beam, every 3 s (the fake SDKs' devices in tests/ too).
MotionSettings DeviceHandPoke();

/// A point given on a command line as "x,y,z" (metres); nullopt if it is not three finite
/// numbers.
std::optional<Eigen::Vector3d> ParsePoint(const std::string& text);

class ProbeMotion {
 public:
  /// @throws std::runtime_error naming the kind, or the replay file and line, if bad.
  explicit ProbeMotion(const MotionSettings& settings);
  /// Position at time t_s >= 0; `walk` must be asked at increasing times.
  Eigen::Vector3d At(double t_s);

 private:
  MotionSettings s_;
  std::vector<double> times_;
  std::vector<Eigen::Vector3d> points_;
  std::mt19937 random_;
  Eigen::Vector3d walk_;
  Eigen::Vector3d walk_velocity_;
  double walk_t_ = 0.0;
};

}  // namespace hapfem::client
