#pragma once
// The grouped solver's accuracy indicator (docs/SOLVER.md, "Group count"): how far the elements'
// own rotations stray from their group's one rotation. A group is a linear model in one rotated
// frame, so an element turned by theta against it carries a false stretch of about theta^2 / 2,
// and the forces of that stretch; the largest such angle over the body says how well its groups
// represent its deformation.

#include <vector>

#include "solver/fem_model.h"
#include "solver/group_system.h"

namespace hapfem {

/// Angle between two rotations, rad, in [0, pi].
double RotationAngle(const Mat3& a, const Mat3& b);

/// Each group's rotation at positions x as the grouped solver fits it (RotationFit; the
/// rotation it would give a body resting in that shape). Not realtime.
std::vector<Mat3> FittedGroupRotations(const FemModel& model, const std::vector<int>& group_of_tet,
                                       int groups, RotationFit fit, const Eigen::VectorXd& x);

/// The angle between an element's polar rotation at x and its group's rotation, rad.
/// Realtime-safe.
double ElementRotationSpread(const TetElement& element, const Mat3& group_rotation,
                             const Eigen::VectorXd& x);

/// The largest ElementRotationSpread over the body, rad. Realtime-safe (allocates nothing).
double MaxRotationSpread(const FemModel& model, const std::vector<int>& group_of_tet,
                         const std::vector<Mat3>& group_rotations, const Eigen::VectorXd& x);

/// The live indicator's bookkeeping: the solver measures a few elements per step, cycling
/// through the body, and the largest angle of each complete pass is published. Realtime-safe,
/// single thread (the solver's caller).
class RotationSpreadPasses {
 public:
  explicit RotationSpreadPasses(int num_tets) : num_tets_(num_tets) {}
  /// The element to measure next.
  int next_tet() const { return cursor_; }
  /// Records next_tet()'s angle and moves on; a pass's end publishes its largest angle.
  void Record(double angle_rad);
  /// The largest angle of the last complete pass, rad; 0 before the first.
  double last_pass_max_rad() const { return last_pass_max_rad_; }
  /// Starts over (a body reset): nothing published until a new pass completes.
  void Reset();

 private:
  int num_tets_;
  int cursor_ = 0;
  double pass_max_rad_ = 0.0;
  double last_pass_max_rad_ = 0.0;
};

}  // namespace hapfem
