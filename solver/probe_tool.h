#pragma once
// The rigid tools a probe can be (issue 7): a sphere, or a capsule (a tool shaft: the points
// within `radius_m` of a segment of `length_m` along the tool's local z axis, centred on its
// reference point). Geometry only: closest points, and the closest point of a triangle.

#include <Eigen/Geometry>

#include "solver/types.h"

namespace hapfem {

enum class ToolShape { kSphere, kCapsule };

struct ProbeTool {
  ToolShape shape = ToolShape::kSphere;
  double radius_m = 0.01;  // m, > 0
  double length_m = 0.0;   // m, >= 0: the capsule's segment (0 for a sphere)
};

/// A tool at a pose: its axis segment in the world frame.
struct PlacedTool {
  PlacedTool(const ProbeTool& tool, const Vec3& position_m, const Eigen::Quaterniond& orientation);
  /// The point of the axis segment closest to `x`.
  Vec3 ClosestAxisPoint(const Vec3& x) const;

  Vec3 centre;     // the reference point, m
  Vec3 half_axis;  // from the centre to one end of the segment, m (zero for a sphere)
  double radius_m;
};

/// The point of triangle (a, b, c) closest to `p`, with its barycentric weights (w0 a + w1 b
/// + w2 c; each in [0, 1], summing to 1). Ericson, "Real-Time Collision Detection", 5.1.5.
Vec3 ClosestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                            double weights[3]);

}  // namespace hapfem
