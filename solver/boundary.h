#pragma once
// Boundary conditions and loads: fixed (Dirichlet) nodes, gravity, per-node forces.

#include <vector>

#include "solver/tet_mesh.h"

namespace hapfem {

struct AxisAlignedBox {
  Vec3 min_m = Vec3::Zero();
  Vec3 max_m = Vec3::Zero();
};

struct NodalForce {
  int node = 0;
  Vec3 force_n = Vec3::Zero();  // N, world frame
};

struct BoundaryConditions {
  std::vector<int> fixed_nodes;          // nodes held at their rest position
  Vec3 gravity_m_per_s2 = Vec3::Zero();  // m/s^2, world frame
  std::vector<NodalForce> nodal_forces;  // constant external forces
};

/// Nodes whose rest position lies inside the box (bounds inclusive), ascending.
std::vector<int> NodesInBox(const TetMesh& mesh, const AxisAlignedBox& box);

/// @throws ValidationError for a node index out of range or a non-finite vector.
void ValidateBoundary(const BoundaryConditions& bc, const TetMesh& mesh);

}  // namespace hapfem
