#pragma once
// Whether a triangle surface bounds a solid that can be filled with tetrahedra: closed,
// manifold, consistently oriented with its normals outward, free of self-intersections, and
// with no shell inside another (docs/MESHING.md "What is checked").

#include <string>
#include <vector>

#include "mesher/surface_mesh.h"

namespace hapfem::mesher {

struct SurfaceSummary {
  int triangles = 0;
  int vertices = 0;  // used by a triangle
  int shells = 0;    // connected closed parts, each one solid
  double volume_m3 = 0.0;
  double area_m2 = 0.0;
  std::vector<int> shell_of_triangle;  // which shell each triangle bounds, 0-based
};

/// Checks the surface and returns its measures. @param source names it in errors.
/// @throws io::InputError "source: what, where (a triangle and its position, or an edge);
///         what to do", for the first problem found in this order: a triangle without area,
///         an edge of one triangle (a hole), an edge of three or more, a vertex where two
///         parts touch, neighbours that disagree on the orientation, a shell whose normals
///         point inward, two triangles that cross, a shell inside another.
SurfaceSummary CheckSurface(const SurfaceMesh& surface, const std::string& source);

/// Every triangle's vertex order reversed (its normal flipped): hapfem-mesh --flip-normals.
void FlipNormals(SurfaceMesh* surface);

}  // namespace hapfem::mesher
