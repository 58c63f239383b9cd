#pragma once
// Points carried by a tetrahedral mesh (docs/MESHING.md, "A visual surface"): each point is
// bound at rest to one tet by its barycentric coordinates, so that x = sum_k w_k x_(node k)
// follows the tet as it deforms. A point outside every tet is bound to the tet under its
// nearest point of the mesh's surface; its weights then extrapolate (some are negative), which
// still puts it exactly where it was at rest.

#include <array>
#include <span>
#include <vector>

#include "solver/tet_mesh.h"

namespace hapfem::mesher {

struct TetBinding {
  int tet = -1;
  std::array<double, 4> weights{};  // of the tet's nodes, in its order; they sum to 1
};

struct TetEmbedding {
  std::vector<TetBinding> bindings;        // one per point
  std::vector<double> surface_distance_m;  // from each point to the mesh's surface, at rest
  int outside_count = 0;                   // points in no tet
};

/// Binds every point; O(points + tets) with a uniform grid over the rest positions.
TetEmbedding EmbedPoints(const TetMesh& mesh, std::span<const Vec3> points_m);

}  // namespace hapfem::mesher
