#include "bench/haptics/haptic_rig.h"

#include <limits>

namespace hapfem::haptics {

HapticRig::HapticRig(const io::SceneConfig& config, const ContactSettings& contact)
    : scene_(io::BuildScene(config)),
      solver_(io::MakeGroupedSolver(scene_)),
      contact_(std::make_unique<ProxyContact>(scene_.model.get(), solver_.get(), contact)),
      state_(RestState(*scene_.model)) {}

ProbeResult HapticRig::Step(const ProbeDrive& drive) {
  ProbeResult result;
  contact_->Step({&drive, 1}, &state_, {&result, 1});
  return result;
}

void HapticRig::Settle(int ticks) {
  const ProbeDrive none;
  for (int i = 0; i < ticks; ++i) Step(none);
}

double HapticRig::SurfaceZ(double x, double y) const {
  // The triangles of the surface whose projection holds (x, y): the highest crossing.
  double best = -std::numeric_limits<double>::infinity();
  for (const Triangle& t : model().mesh().surface()) {
    const Vec3 a = NodeOf(state_.positions_m, t[0]), b = NodeOf(state_.positions_m, t[1]),
               c = NodeOf(state_.positions_m, t[2]);
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-15) continue;
    const double u = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / det;
    const double v = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / det;
    if (u < -1e-9 || v < -1e-9 || u + v > 1 + 1e-9) continue;
    best = std::max(best, a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z()));
  }
  return best;
}

ProbeDrive SphereDrive(double x, double y, double surface_z, double depth_m, double radius_m,
                       double coupling_n_per_m) {
  ProbeDrive d;
  d.active = true;
  d.tool = {ToolShape::kSphere, radius_m, 0.0};
  d.position_m = Vec3(x, y, surface_z + radius_m - depth_m);
  d.coupling = {coupling_n_per_m, 0.0};
  return d;
}

}  // namespace hapfem::haptics
