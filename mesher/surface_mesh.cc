#include "mesher/surface_mesh.h"

#include <cstdio>
#include <string>

namespace hapfem::mesher {

Bounds BoundsOf(const SurfaceMesh& surface) {
  Bounds b;
  if (surface.vertices_m.empty()) return b;
  b.min_m = b.max_m = surface.vertices_m.front();
  for (const Vec3& v : surface.vertices_m) {
    b.min_m = b.min_m.cwiseMin(v);
    b.max_m = b.max_m.cwiseMax(v);
  }
  return b;
}

namespace {

// The parity of the crossings of the ray p + s d (s > 0) with the triangles (Moller-Trumbore).
bool OddCrossings(const SurfaceMesh& s, const std::vector<int>& triangles, const Vec3& p,
                  const Vec3& d) {
  int crossings = 0;
  const int n =
      triangles.empty() ? static_cast<int>(s.triangles.size()) : static_cast<int>(triangles.size());
  for (int k = 0; k < n; ++k) {
    const Triangle& t = s.triangles[triangles.empty() ? k : triangles[k]];
    const Vec3& a = s.vertices_m[t[0]];
    const Vec3 e1 = s.vertices_m[t[1]] - a;
    const Vec3 e2 = s.vertices_m[t[2]] - a;
    const Vec3 h = d.cross(e2);
    const double det = e1.dot(h);
    if (det == 0.0) continue;
    const Vec3 w = p - a;
    const double u = w.dot(h) / det;
    const Vec3 q = w.cross(e1);
    const double v = d.dot(q) / det;
    if (u < 0 || v < 0 || u + v > 1) continue;
    if (e2.dot(q) / det > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

}  // namespace

bool Encloses(const SurfaceMesh& s, const std::vector<int>& triangles, const Vec3& p) {
  // Three directions with no rational ratio between their components: a ray through an edge or
  // a vertex (counted twice or not at all) is outvoted by the other two. The diagonal (1, 1, 1)
  // used before met the edges of an axis-aligned cube from points on a grid.
  static const Vec3 kDirections[3] = {
      Vec3(0.3141592653589793, 0.5772156649015329, 0.7548776662466927).normalized(),
      Vec3(-0.6931471805599453, 0.2718281828459045, 0.6180339887498949).normalized(),
      Vec3(0.4142135623730950, -0.7320508075688772, -0.2360679774997897).normalized()};
  int inside = 0;
  for (const Vec3& d : kDirections) inside += OddCrossings(s, triangles, p, d);
  return inside >= 2;
}

std::string DescribeTriangle(const SurfaceMesh& surface, int triangle) {
  const Triangle& t = surface.triangles[triangle];
  const Vec3 c =
      (surface.vertices_m[t[0]] + surface.vertices_m[t[1]] + surface.vertices_m[t[2]]) / 3;
  char text[128];
  std::snprintf(text, sizeof text, "triangle %d at (%.6g, %.6g, %.6g) m", triangle, c.x(), c.y(),
                c.z());
  return text;
}

}  // namespace hapfem::mesher
