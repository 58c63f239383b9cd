#pragma once
// Surfaces for the mesher's tests, made here (no data files), and the files that hold them.

#include <string>

#include "mesher/surface_mesh.h"

namespace hapfem::mesher::testing {

/// A sphere: an icosahedron subdivided `subdivisions` times (20 * 4^s triangles), normals out.
SurfaceMesh Icosphere(double radius_m, int subdivisions, const Vec3& center_m = Vec3::Zero());
/// a followed by b (their vertices kept apart).
SurfaceMesh Joined(const SurfaceMesh& a, const SurfaceMesh& b);

std::string StlAscii(const SurfaceMesh& s);
std::string StlBinary(const SurfaceMesh& s);
std::string Obj(const SurfaceMesh& s);  // polygons as given (triangles)
std::string PlyAscii(const SurfaceMesh& s);

}  // namespace hapfem::mesher::testing
