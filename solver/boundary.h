#pragma once
// Boundary conditions and loads: fixed (Dirichlet) nodes, gravity, per-node forces; and the
// regions of space that select fixed nodes (docs/CONFIG.md, [boundary]).

#include <vector>

#include "solver/tet_mesh.h"

namespace hapfem {

struct AxisAlignedBox {
  Vec3 min_m = Vec3::Zero();
  Vec3 max_m = Vec3::Zero();
};

/// The points p with (p - point_m) . normal <= 0: on the plane or behind it.
struct HalfSpace {
  Vec3 point_m = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  // unit
};

struct Ball {
  Vec3 center_m = Vec3::Zero();
  double radius_m = 0.0;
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

/// Nodes whose rest position satisfies `inside`, ascending.
template <typename Inside>
std::vector<int> NodesWhere(const TetMesh& mesh, const Inside& inside) {
  std::vector<int> nodes;
  for (int i = 0; i < mesh.num_nodes(); ++i)
    if (inside(mesh.rest_positions()[i])) nodes.push_back(i);
  return nodes;
}
/// Nodes whose rest position lies inside the box (bounds inclusive), ascending.
std::vector<int> NodesInBox(const TetMesh& mesh, const AxisAlignedBox& box);
/// Nodes on the plane or behind it (a tolerance of 1e-9 of the mesh's size), ascending.
std::vector<int> NodesBehindPlane(const TetMesh& mesh, const HalfSpace& half_space);
/// Nodes within the ball (its boundary included), ascending.
std::vector<int> NodesInBall(const TetMesh& mesh, const Ball& ball);

/// @throws ValidationError for a node index out of range or a non-finite vector.
void ValidateBoundary(const BoundaryConditions& bc, const TetMesh& mesh);

}  // namespace hapfem
