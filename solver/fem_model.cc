#include "solver/fem_model.h"

#include <stdexcept>
#include <string>

namespace hapfem {

FemModel::FemModel(TetMesh mesh, const Material& material, const RayleighDamping& damping,
                   const BoundaryConditions& boundary)
    : FemModel(std::move(mesh), MaterialRegions{{material}, {}}, damping, boundary) {}

FemModel::FemModel(TetMesh mesh, const MaterialRegions& materials, const RayleighDamping& damping,
                   const BoundaryConditions& boundary)
    : mesh_(std::move(mesh)), materials_(materials), damping_(damping), boundary_(boundary) {
  if (materials_.materials.empty()) throw std::invalid_argument("no material");
  for (const Material& m : materials_.materials) ValidateMaterial(m);
  const int num_materials = static_cast<int>(materials_.materials.size());
  if (!materials_.material_of_tet.empty()) {
    if (static_cast<int>(materials_.material_of_tet.size()) != mesh_.num_tets())
      throw std::invalid_argument("material_of_tet must hold one material per tet");
    for (int m : materials_.material_of_tet) {
      if (m < 0 || m >= num_materials)
        throw std::invalid_argument("material_of_tet holds " + std::to_string(m) +
                                    ", not a material index in [0, " +
                                    std::to_string(num_materials) + ")");
    }
  }
  ValidateDamping(damping_);
  ValidateBoundary(boundary_, mesh_);

  const int n = mesh_.num_nodes();
  std::vector<LameParameters> lame;
  for (const Material& m : materials_.materials) lame.push_back(ToLame(m));
  elements_.reserve(mesh_.num_tets());
  element_node_mass_kg_.reserve(mesh_.num_tets());
  node_mass_kg_ = Eigen::VectorXd::Zero(n);
  for (int t = 0; t < mesh_.num_tets(); ++t) {
    const Tet& tet = mesh_.tets()[t];
    const int material = materials_.material_of_tet.empty() ? 0 : materials_.material_of_tet[t];
    const auto& x = mesh_.rest_positions();
    elements_.push_back(
        BuildTetElement(tet, {x[tet[0]], x[tet[1]], x[tet[2]], x[tet[3]]}, lame[material]));
    const double m =
        LumpedNodeMass(elements_.back(), materials_.materials[material].density_kg_per_m3);
    element_node_mass_kg_.push_back(m);
    for (int a : tet) node_mass_kg_[a] += m;
  }

  rest_positions_m_.resize(3 * n);
  external_force_n_.resize(3 * n);
  for (int i = 0; i < n; ++i) {
    NodeOf(rest_positions_m_, i) = mesh_.rest_positions()[i];
    NodeOf(external_force_n_, i) = node_mass_kg_[i] * boundary_.gravity_m_per_s2;
  }
  for (const NodalForce& f : boundary_.nodal_forces) NodeOf(external_force_n_, f.node) += f.force_n;

  is_fixed_.assign(n, 0);
  for (int i : boundary_.fixed_nodes) is_fixed_[i] = 1;
}

}  // namespace hapfem
