#include "solver/boundary.h"

#include <string>

#include "solver/validation.h"

namespace hapfem {

std::vector<int> NodesInBox(const TetMesh& mesh, const AxisAlignedBox& box) {
  return NodesWhere(mesh, [&](const Vec3& p) {
    return (p.array() >= box.min_m.array()).all() && (p.array() <= box.max_m.array()).all();
  });
}

std::vector<int> NodesBehindPlane(const TetMesh& mesh, const HalfSpace& h) {
  // Nodes generated on the plane (a mesh's flat face) count as on it despite rounding.
  const double tolerance_m = 1e-9 * (mesh.bounds_max() - mesh.bounds_min()).norm();
  return NodesWhere(mesh,
                    [&](const Vec3& p) { return (p - h.point_m).dot(h.normal) <= tolerance_m; });
}

std::vector<int> NodesInBall(const TetMesh& mesh, const Ball& ball) {
  return NodesWhere(mesh,
                    [&](const Vec3& p) { return (p - ball.center_m).norm() <= ball.radius_m; });
}

void ValidateBoundary(const BoundaryConditions& bc, const TetMesh& mesh) {
  const auto check_node = [&](int node, const std::string& field) {
    RequireValue(node >= 0 && node < mesh.num_nodes(), field, node,
                 "a node index in [0, " + std::to_string(mesh.num_nodes()) + ")");
  };
  const auto check_finite = [](const Vec3& v, const std::string& field) {
    if (!v.allFinite()) throw ValidationError(field, field + ": must be finite");
  };
  for (size_t i = 0; i < bc.fixed_nodes.size(); ++i) {
    check_node(bc.fixed_nodes[i], "boundary.fixed_nodes[" + std::to_string(i) + "]");
  }
  check_finite(bc.gravity_m_per_s2, "boundary.gravity_m_per_s2");
  for (size_t i = 0; i < bc.nodal_forces.size(); ++i) {
    const std::string where = "boundary.nodal_force[" + std::to_string(i) + "]";
    check_node(bc.nodal_forces[i].node, where + ".node");
    check_finite(bc.nodal_forces[i].force_n, where + ".force_n");
  }
}

}  // namespace hapfem
