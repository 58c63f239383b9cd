#pragma once
// A triangle surface as hapfem-mesh reads it (docs/MESHING.md): what it checks and turns into
// tetrahedra. Plain data; surface_check.h says when it bounds a solid.

#include <string>
#include <vector>

#include "solver/types.h"

namespace hapfem::mesher {

struct SurfaceMesh {
  std::vector<Vec3> vertices_m;     // m, one per distinct position
  std::vector<Triangle> triangles;  // vertex indices, in the file's order
};

/// Axis-aligned bounds of the vertices, m (min, max); both zero for no vertex.
struct Bounds {
  Vec3 min_m = Vec3::Zero();
  Vec3 max_m = Vec3::Zero();
  double diagonal_m() const { return (max_m - min_m).norm(); }
};
Bounds BoundsOf(const SurfaceMesh& surface);

/// Whether point p is inside the closed surface made of `triangles` (all of them when empty):
/// the parity of the crossings of rays from p in three directions, by majority (a ray that
/// grazes an edge or a vertex is outvoted). O(triangles).
bool Encloses(const SurfaceMesh& surface, const std::vector<int>& triangles, const Vec3& p_m);

/// "triangle 12 at (0.01, 0.02, 0.03) m": a triangle named by its index and centroid, for
/// errors that point at a place on the surface.
std::string DescribeTriangle(const SurfaceMesh& surface, int triangle);

}  // namespace hapfem::mesher
