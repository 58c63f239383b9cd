#pragma once
// Structured tetrahedral mesh of an axis-aligned box: a cantilever beam or a cube in one line.

#include <array>

#include "solver/tet_mesh.h"

namespace hapfem {

struct BoxMeshSpec {
  std::array<int, 3> cells = {8, 2, 2};  // cells along x, y, z; each >= 1
  Vec3 size_m = Vec3(0.4, 0.1, 0.1);     // edge lengths, m; each > 0
  Vec3 origin_m = Vec3::Zero();          // minimum corner, m
  int tets_per_cell = 5;                 // 5 (mirrored in alternate cells) or 6 (Kuhn split)
};

/// Builds the mesh. Nodes are numbered x fastest, then y, then z:
/// node(i, j, k) = i + (cells_x + 1) * (j + (cells_y + 1) * k).
/// With 5 tets per cell, neighbouring cells alternate their split so that faces conform.
/// @throws ValidationError naming the bad field (keys as in the scene config, mesh.box.*).
TetMesh GenerateBoxMesh(const BoxMeshSpec& spec);

}  // namespace hapfem
