#include "solver/fem_model.h"

namespace hapfem {

FemModel::FemModel(TetMesh mesh, const Material& material, const RayleighDamping& damping,
                   const BoundaryConditions& boundary)
    : mesh_(std::move(mesh)), material_(material), damping_(damping), boundary_(boundary) {
  ValidateMaterial(material_);
  ValidateDamping(damping_);
  ValidateBoundary(boundary_, mesh_);

  const int n = mesh_.num_nodes();
  const LameParameters lame = ToLame(material_);
  elements_.reserve(mesh_.num_tets());
  node_mass_kg_ = Eigen::VectorXd::Zero(n);
  for (const Tet& tet : mesh_.tets()) {
    const auto& x = mesh_.rest_positions();
    elements_.push_back(BuildTetElement(tet, {x[tet[0]], x[tet[1]], x[tet[2]], x[tet[3]]}, lame));
    const double m = LumpedNodeMass(elements_.back(), material_.density_kg_per_m3);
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
