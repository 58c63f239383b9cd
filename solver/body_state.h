#pragma once
// The mutable state of a body: what a step advances and what gets published.

#include <Eigen/Core>

namespace hapfem {

class FemModel;

struct BodyState {
  Eigen::VectorXd positions_m;         // m, (3 * num_nodes), world frame
  Eigen::VectorXd velocities_m_per_s;  // m/s, (3 * num_nodes)
};

/// The body at rest: rest positions, zero velocity.
BodyState RestState(const FemModel& model);

}  // namespace hapfem
