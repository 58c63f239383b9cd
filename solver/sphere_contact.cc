#include "solver/sphere_contact.h"

#include <algorithm>
#include <cmath>

#include "solver/validation.h"

namespace hapfem {

SphereContact::SphereContact(const FemModel& model, double timestep_s,
                             const SphereContactSettings& settings) {
  RequireValue(timestep_s > 0, "time.timestep_s", timestep_s, "> 0");
  RequireValue(settings.stiffness_scale > 0 && settings.stiffness_scale <= 1,
               "contact.stiffness_scale", settings.stiffness_scale, "in (0, 1]");
  RequireValue(settings.damping_ratio >= 0 && settings.damping_ratio <= 1, "contact.damping_ratio",
               settings.damping_ratio, "in [0, 1]");
  for (int i : SurfaceNodes(model.mesh())) {
    if (model.is_fixed()[i]) continue;
    const double m = model.node_mass_kg()[i];
    const double k = settings.stiffness_scale * m / (timestep_s * timestep_s);
    surface_nodes_.push_back(i);
    stiffness_n_per_m_.push_back(k);
    damping_n_s_per_m_.push_back(settings.damping_ratio * 2.0 * std::sqrt(k * m));
  }
  touched_.reserve(surface_nodes_.size());
  node_forces_ = Eigen::VectorXd::Zero(model.num_dofs());
}

void SphereContact::Compute(std::span<const SphereProbe> probes, const Eigen::VectorXd& positions_m,
                            const Eigen::VectorXd& velocities_m_per_s,
                            std::span<ProbeReaction> reactions) {
  for (int node : touched_) NodeOf(node_forces_, node).setZero();
  touched_.clear();
  for (size_t p = 0; p < probes.size(); ++p) {
    const SphereProbe& probe = probes[p];
    ProbeReaction& reaction = reactions[p];
    reaction = ProbeReaction();
    if (!(probe.radius_m > 0)) continue;
    const double r2 = probe.radius_m * probe.radius_m;
    for (size_t s = 0; s < surface_nodes_.size(); ++s) {
      const int node = surface_nodes_[s];
      const Vec3 offset = NodeOf(positions_m, node) - probe.centre_m;
      const double d2 = offset.squaredNorm();
      if (d2 >= r2) continue;
      const double distance = std::sqrt(d2);
      // Out of the sphere along its radius (any direction for a node at the very centre).
      const Vec3 outward = distance > 0 ? Vec3(offset / distance) : Vec3::UnitZ();
      const double depth = probe.radius_m - distance;
      const double approach_speed =
          (probe.velocity_m_per_s - NodeOf(velocities_m_per_s, node)).dot(outward);
      // Spring-damper along the radius, unilateral: it pushes the node out, never pulls it in.
      const double magnitude =
          std::max(0.0, stiffness_n_per_m_[s] * depth + damping_n_s_per_m_[s] * approach_speed);
      if (magnitude > 0) {
        if (NodeOf(node_forces_, node).isZero(0.0)) touched_.push_back(node);
        NodeOf(node_forces_, node) += magnitude * outward;
        reaction.force_n -= magnitude * outward;
      }
      ++reaction.contact_count;

      // Keep the deepest few, deepest first.
      const NodeContact contact{node, NodeOf(positions_m, node), -outward, -depth};
      int at = reaction.reported;
      while (at > 0 && reaction.contacts[at - 1].gap_m > contact.gap_m) --at;
      if (at >= ProbeReaction::kMaxReported) continue;
      const int last = std::min(reaction.reported, ProbeReaction::kMaxReported - 1);
      for (int k = last; k > at; --k) reaction.contacts[k] = reaction.contacts[k - 1];
      reaction.contacts[at] = contact;
      reaction.reported = std::min(reaction.reported + 1, ProbeReaction::kMaxReported);
    }
  }
}

}  // namespace hapfem
