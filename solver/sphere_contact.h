#pragma once
// Contact of rigid spherical probes with the surface nodes of a body, as node forces the solver
// applies in its next step (GroupedSolver::set_contact_forces), and the reaction on each probe.
//
// This is the interim contact model of the daemon (docs/OPERATIONS.md "Contact"): a surface node
// inside a sphere is pushed out along the sphere's radius by a spring-damper whose stiffness
// follows the node's lumped mass, k_i = stiffness_scale m_i / dt^2, and whose damping is
// critical-fraction, c_i = damping_ratio 2 sqrt(k_i m_i). Scaling by m_i / dt^2 keeps the
// explicit contact force stable at any mesh resolution (k_i dt^2 / m_i < 1 for a scale below 1)
// and needs no tuning per scene; the force is unilateral (never pulls). The probe feels the
// opposite of the sum: F_probe = -sum_i f_i, N. The force acts through the sphere's centre, so it
// carries no torque about it.

#include <span>
#include <vector>

#include "solver/fem_model.h"

namespace hapfem {

struct SphereProbe {
  Vec3 centre_m = Vec3::Zero();          // m, world
  Vec3 velocity_m_per_s = Vec3::Zero();  // m/s, world
  double radius_m = 0.0;                 // m, > 0 (0: the probe is inactive)
};

/// One node in contact, for the device's local model.
struct NodeContact {
  int node = -1;
  Vec3 point_m = Vec3::Zero();  // the node's position, m
  Vec3 normal = Vec3::Zero();   // unit, out of the body towards the probe's centre
  double gap_m = 0.0;           // signed distance to the sphere along the normal (< 0: inside)
};

struct ProbeReaction {
  Vec3 force_n = Vec3::Zero();  // on the probe, N, world
  int contact_count = 0;        // nodes inside the sphere
  /// The deepest contacts, deepest first (the rest are counted only).
  static constexpr int kMaxReported = 4;
  NodeContact contacts[kMaxReported];
  int reported = 0;
};

struct SphereContactSettings {
  double stiffness_scale = 0.25;  // k_i = scale m_i / dt^2, in (0, 1]
  double damping_ratio = 0.5;     // c_i = ratio 2 sqrt(k_i m_i), in [0, 1]
};

class SphereContact {
 public:
  /// Takes the model's free surface nodes and their springs. @param timestep_s > 0.
  /// @throws ValidationError naming the setting (contact.stiffness_scale, ...).
  SphereContact(const FemModel& model, double timestep_s, const SphereContactSettings& settings);

  /// Computes the contact forces of the probes on the body at `positions_m` /
  /// `velocities_m_per_s` (3 * num_nodes), and each probe's reaction (reactions.size() ==
  /// probes.size()). The forces stay in node_forces() until the next call. Realtime-safe:
  /// allocates nothing.
  void Compute(std::span<const SphereProbe> probes, const Eigen::VectorXd& positions_m,
               const Eigen::VectorXd& velocities_m_per_s, std::span<ProbeReaction> reactions);

  /// The forces on every node from the last Compute, N, (3 * num_nodes), world.
  const Eigen::VectorXd& node_forces() const { return node_forces_; }

 private:
  std::vector<int> surface_nodes_;  // the nodes that can be touched: free ones on the surface
  std::vector<double> stiffness_n_per_m_;  // per surface node
  std::vector<double> damping_n_s_per_m_;  // per surface node
  std::vector<int> touched_;               // nodes with a nonzero force, to clear next time
  Eigen::VectorXd node_forces_;
};

}  // namespace hapfem
