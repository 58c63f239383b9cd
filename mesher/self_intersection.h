#pragma once
// Finding triangles of a surface that cross each other.

#include <optional>
#include <utility>

#include "mesher/surface_mesh.h"

namespace hapfem::mesher {

/// Two triangles that cross (an edge of one passes through the other), or nothing. Coplanar
/// overlaps are not found.
/// Triangles that share a vertex or an edge are judged only on what they do not share, so the
/// neighbours of a closed surface never count. Grid broad phase: about linear in the
/// triangles for a surface of similar-sized triangles.
std::optional<std::pair<int, int>> FindCrossingTriangles(const SurfaceMesh& surface);

}  // namespace hapfem::mesher
