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
