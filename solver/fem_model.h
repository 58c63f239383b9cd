#pragma once
// The immutable description of a deformable body: mesh, material, damping, loads, and the rest
// data of every element, built once. Solvers read it; nothing changes it after construction.

#include <vector>

#include <Eigen/Core>

#include "solver/boundary.h"
#include "solver/material.h"
#include "solver/tet_element.h"
#include "solver/tet_mesh.h"

namespace hapfem {

/// Materials by tet (a stiffer tumour in softer tissue): tet t is materials[material_of_tet[t]];
/// with material_of_tet empty every tet is materials[0].
struct MaterialRegions {
  std::vector<Material> materials;
  std::vector<int> material_of_tet;
};

class FemModel {
 public:
  /// @throws std::invalid_argument for an invalid material, damping or boundary, or a
  ///         material_of_tet that is not one valid index per tet.
  FemModel(TetMesh mesh, const MaterialRegions& materials, const RayleighDamping& damping,
           const BoundaryConditions& boundary);
  /// One material for every tet.
  FemModel(TetMesh mesh, const Material& material, const RayleighDamping& damping,
           const BoundaryConditions& boundary);

  const TetMesh& mesh() const { return mesh_; }
  const Material& material_of_tet(int t) const {
    return materials_
        .materials[materials_.material_of_tet.empty() ? 0 : materials_.material_of_tet[t]];
  }
  /// What each of element e's four nodes gets of its mass, rho V / 4, kg.
  double element_node_mass_kg(int e) const { return element_node_mass_kg_[e]; }
  const RayleighDamping& damping() const { return damping_; }
  const BoundaryConditions& boundary() const { return boundary_; }
  const std::vector<TetElement>& elements() const { return elements_; }
  int num_nodes() const { return mesh_.num_nodes(); }
  int num_dofs() const { return 3 * mesh_.num_nodes(); }

  /// Lumped node masses, kg, (num_nodes).
  const Eigen::VectorXd& node_mass_kg() const { return node_mass_kg_; }
  /// Rest positions, m, (3 * num_nodes).
  const Eigen::VectorXd& rest_positions_m() const { return rest_positions_m_; }
  /// Constant external force: gravity on the lumped masses plus nodal forces, N, (3 * num_nodes).
  const Eigen::VectorXd& external_force_n() const { return external_force_n_; }
  /// 1 for a fixed node, 0 for a free one, (num_nodes).
  const std::vector<uint8_t>& is_fixed() const { return is_fixed_; }
  bool has_fixed_nodes() const { return !boundary_.fixed_nodes.empty(); }
  double total_mass_kg() const { return node_mass_kg_.sum(); }

 private:
  TetMesh mesh_;
  MaterialRegions materials_;
  RayleighDamping damping_;
  BoundaryConditions boundary_;
  std::vector<TetElement> elements_;
  std::vector<double> element_node_mass_kg_;
  Eigen::VectorXd node_mass_kg_;
  Eigen::VectorXd rest_positions_m_;
  Eigen::VectorXd external_force_n_;
  std::vector<uint8_t> is_fixed_;
};

}  // namespace hapfem
