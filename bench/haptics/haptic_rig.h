#pragma once
// hapfem-haptics' bench: a scene's body with the grouped solver and the proxy contact, stepped
// one tick at a time in process (no network), and the scripted probe motions of the checks.

#include <memory>

#include "solver/io/scene.h"
#include "solver/proxy_contact.h"

namespace hapfem::haptics {

class HapticRig {
 public:
  HapticRig(const io::SceneConfig& config, const ContactSettings& contact);

  /// One tick with one probe.
  ProbeResult Step(const ProbeDrive& drive);
  /// Ticks without a probe (the body settles under its loads).
  void Settle(int ticks);

  const FemModel& model() const { return *scene_.model; }
  BodyState& state() { return state_; }
  const BodyState& state() const { return state_; }
  ProxyContact& contact() { return *contact_; }
  double timestep_s() const { return solver_->settings().timestep_s; }
  /// The top surface's height above (x, y): the highest surface point there, m.
  double SurfaceZ(double x, double y) const;

 private:
  io::Scene scene_;
  std::unique_ptr<GroupedSolver> solver_;
  std::unique_ptr<ProxyContact> contact_;
  BodyState state_;
};

/// A sphere probe whose lowest point is `depth_m` below `surface_z` at (x, y) (negative: above).
ProbeDrive SphereDrive(double x, double y, double surface_z, double depth_m, double radius_m,
                       double coupling_n_per_m);

}  // namespace hapfem::haptics
