#pragma once
// A render mesh for viewers (docs/MESHING.md, "A visual surface"): an artist's surface, finer
// than the FEM's, with its own normals and texture coordinates. It need not be closed or
// manifold; it is drawn, never simulated or touched (contact stays on the FEM surface).

#include <filesystem>
#include <vector>

#include "solver/types.h"

namespace hapfem::mesher {

/// At most this many vertices (the binding's 32 bytes each on the wire; the frames' size).
inline constexpr size_t kMaxVisualVertices = 1'000'000;

struct VisualSurface {
  std::vector<Vec3> positions_m;            // m, at rest
  std::vector<Vec3> normals;                // unit, one per vertex
  std::vector<Eigen::Vector2d> tex_coords;  // (u, v) per vertex; empty when the file has none
  std::vector<Triangle> triangles;          // counter-clockwise seen from the side drawn
};

/// The file's triangles with their vertices as the file splits them (a vertex on a seam of
/// normals or texture coordinates is one per side); normals the file lacks are made smooth
/// (area-weighted), texture coordinates are the file's first set.
/// @param length_unit_m metres per file unit, > 0.
/// @throws io::InputError "file: what" for an unreadable file (assimp_import.h), no triangle,
///         more than kMaxVisualVertices vertices, or a position that is not finite (a normal
///         that is not, at a degenerate triangle, becomes +z).
VisualSurface ReadVisualSurface(const std::filesystem::path& path, double length_unit_m = 1.0);

}  // namespace hapfem::mesher
