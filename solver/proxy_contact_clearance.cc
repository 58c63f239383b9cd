// ProxyContact: whether a tool is clear of the body, so that a proxy may start at it. The
// contacts measure the distance from the tool's axis to the surface without a side: a proxy
// whose axis started inside the body would be pushed away from the surface around it, deeper
// in, and stay there. So a proxy starts (a new probe, or after a reset of the body) only where
// its axis is outside the closed surface: its centre outside, and (a capsule) its segment
// through no surface triangle. A tool that only dips into the body starts where it is and is
// pushed out like any press. Realtime-safe: loops over the surface, no allocation.
#include <cmath>

#include "solver/proxy_contact.h"

namespace hapfem {
namespace {

// A ray direction no mesh of ours is aligned with (box meshes are axis-aligned).
const Vec3 kRayDirection = Vec3(0.3713, 0.5612, 0.7397).normalized();

// The parameter t at which origin + t direction crosses triangle (a, b, c), or -1 (Moller and
// Trumbore, "Fast, minimum storage ray-triangle intersection", 1997).
double Crossing(const Vec3& origin, const Vec3& direction, const Vec3& a, const Vec3& b,
                const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 p = direction.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return -1;  // parallel
  const Vec3 s = origin - a;
  const double u = s.dot(p) / det;
  if (u < 0 || u > 1) return -1;
  const Vec3 q = s.cross(e1);
  const double v = direction.dot(q) / det;
  if (v < 0 || u + v > 1) return -1;
  return e2.dot(q) / det;
}

}  // namespace

bool ProxyContact::ToolClear(const PlacedTool& tool, const Eigen::VectorXd& x) const {
  const bool capsule = tool.half_axis.squaredNorm() > 0;
  const Vec3 end = tool.centre - tool.half_axis;
  int crossings = 0;
  for (const Triangle& t : triangles_) {
    const Vec3 a = NodeOf(x, t[0]), b = NodeOf(x, t[1]), c = NodeOf(x, t[2]);
    crossings += Crossing(tool.centre, kRayDirection, a, b, c) > 0;
    if (capsule) {
      const double along = Crossing(end, 2.0 * tool.half_axis, a, b, c);
      if (along >= 0 && along <= 1) return false;  // the segment passes through the surface
    }
  }
  return crossings % 2 == 0;  // an odd count: the centre is inside
}

}  // namespace hapfem
