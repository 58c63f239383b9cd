#include "solver/probe_tool.h"

#include <algorithm>

namespace hapfem {

PlacedTool::PlacedTool(const ProbeTool& tool, const Vec3& position_m,
                       const Eigen::Quaterniond& orientation)
    : centre(position_m),
      half_axis(tool.shape == ToolShape::kCapsule
                    ? Vec3(orientation * Vec3(0, 0, 0.5 * tool.length_m))
                    : Vec3::Zero()),
      radius_m(tool.radius_m) {}

Vec3 PlacedTool::ClosestAxisPoint(const Vec3& x) const {
  const double length_sq = half_axis.squaredNorm();
  if (length_sq == 0.0) return centre;
  const double t = std::clamp((x - centre).dot(half_axis) / length_sq, -1.0, 1.0);
  return centre + t * half_axis;
}

Vec3 ClosestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                            double w[3]) {
  const auto set = [&](double w0, double w1, double w2) {
    w[0] = w0;
    w[1] = w1;
    w[2] = w2;
    return Vec3(w0 * a + w1 * b + w2 * c);
  };
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return set(1, 0, 0);
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return set(0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return set(1 - v, v, 0);
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return set(0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double u = d2 / (d2 - d6);
    return set(1 - u, 0, u);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double u = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return set(0, 1 - u, u);
  }
  const double denominator = 1.0 / (va + vb + vc);
  const double v = vb * denominator, u = vc * denominator;
  return set(1 - v - u, v, u);
}

}  // namespace hapfem
