#include "solver/group_system.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "solver/block_sparse_matrix.h"
#include "solver/polar_decomposition.h"

namespace hapfem {

BlockSparseMatrix3 AssembleGroupSystem(const FemModel& model, const TetMesh& local_mesh,
                                       const std::vector<int>& tets, double timestep_s,
                                       Eigen::VectorXd* mass_kg) {
  // Mass from this group's tets only; stiffness K_j assembled at rest.
  *mass_kg = Eigen::VectorXd::Zero(local_mesh.num_nodes());
  BlockSparseMatrix3 a(local_mesh);
  for (size_t e = 0; e < tets.size(); ++e) {
    const TetElement& element = model.elements()[tets[e]];
    a.AddElementMatrix(static_cast<int>(e), element.stiffness);
    const double m = model.element_node_mass_kg(tets[e]);
    for (int v : local_mesh.tets()[e]) (*mass_kg)[v] += m;
  }
  a.Scale(timestep_s * timestep_s);
  const double mass_coefficient = 1.0 + timestep_s * model.damping().alpha_per_s;
  for (int i = 0; i < local_mesh.num_nodes(); ++i)
    a.AddToDiagonal(i, mass_coefficient * (*mass_kg)[i]);
  return a;
}

GroupSystem::GroupSystem(const FemModel& model, const std::vector<int>& tets,
                         const std::vector<int>& interface_nodes, double timestep_s,
                         FactorPrecision precision, RotationFit rotation_fit)
    : timestep_s_(timestep_s), mass_coefficient_(1.0 + timestep_s * model.damping().alpha_per_s) {
  // Local copies of the group's nodes, in ascending global order.
  for (int t : tets)
    for (int v : model.mesh().tets()[t]) nodes_.push_back(v);
  std::sort(nodes_.begin(), nodes_.end());
  nodes_.erase(std::unique(nodes_.begin(), nodes_.end()), nodes_.end());
  const int n = num_nodes();

  std::vector<Vec3> local_positions(n);
  for (int i = 0; i < n; ++i) local_positions[i] = model.mesh().rest_positions()[nodes_[i]];
  std::vector<Tet> local_tets;
  for (int t : tets) {
    const Tet& g = model.mesh().tets()[t];
    local_tets.push_back({local_of(g[0]), local_of(g[1]), local_of(g[2]), local_of(g[3])});
  }
  const TetMesh local_mesh = TetMesh::Build(local_positions, local_tets);

  BlockSparseMatrix3 a = AssembleGroupSystem(model, local_mesh, tets, timestep_s, &mass_kg_);
  rest_.resize(3 * n);
  external_force_n_.resize(3 * n);
  global_mass_kg_.resize(n);
  Vec3 rest_centre = Vec3::Zero();
  free_index_.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    const int g = nodes_[i];
    NodeOf(rest_, i) = local_positions[i];
    rest_centre += mass_kg_[i] * local_positions[i];
    global_mass_kg_[i] = model.node_mass_kg()[g];
    // The copy carries its mass share of the node's external force (gravity and nodal loads).
    NodeOf(external_force_n_, i) =
        (mass_kg_[i] / model.node_mass_kg()[g]) * NodeOf(model.external_force_n(), g);
    if (!model.is_fixed()[g]) {
      free_index_[i] = num_free_nodes();
      free_nodes_.push_back(i);
    }
  }
  rest_centre /= mass_kg_.sum();
  // A = sum_i s_i (x_bar_i - x_cm) v_i^T with w_i = s_i v_i: shape matching keeps the mass as
  // the scale s_i, so that A is computed in the same order (bit for bit) as before the choice.
  rotation_scale_.assign(n, 1.0);
  rotation_weight_.assign(n, Vec3::Zero());
  if (rotation_fit == RotationFit::kShapeMatching) {
    for (int i = 0; i < n; ++i) {
      rotation_scale_[i] = mass_kg_[i];
      rotation_weight_[i] = local_positions[i] - rest_centre;
    }
  } else {
    for (int t : tets) {
      const TetElement& e = model.elements()[t];
      for (int k = 0; k < 4; ++k)
        rotation_weight_[local_of(e.nodes[k])] += e.volume_m3 * e.grad_n[k];
    }
  }

  // Couplings of free rows to fixed columns: blocks of A_j off the (lumped) mass diagonal,
  // i.e. of dt^2 K_fc.
  a.ForEachBlock([&](int row, int col, const Mat3& block) {
    if (free_index_[row] >= 0 && free_index_[col] < 0) {
      fixed_coupling_.push_back({free_index_[row], col, block});
    }
  });

  // The interface DOFs go last in the factor.
  std::vector<int> tail;
  for (int global : interface_nodes) {
    const int local = local_of(global);
    if (local < 0 || free_index_[local] < 0)
      throw std::invalid_argument("group system: interface node " + std::to_string(global) +
                                  " is not a free node of the group");
    interface_nodes_.push_back(local);
    for (int d = 0; d < 3; ++d) tail.push_back(3 * free_index_[local] + d);
  }

  // A_j on the free DOFs, factored once.
  std::vector<uint8_t> fixed(n);
  for (int i = 0; i < n; ++i) fixed[i] = free_index_[i] < 0;
  if (num_free_nodes() > 0)
    factor_ = std::make_unique<SparseCholesky>(a.ToSparse(fixed), tail, precision);
}

int GroupSystem::local_of(int global) const {
  const auto it = std::lower_bound(nodes_.begin(), nodes_.end(), global);
  return it != nodes_.end() && *it == global ? static_cast<int>(it - nodes_.begin()) : -1;
}

GroupWork GroupSystem::MakeWork() const {
  GroupWork w;
  const int n = num_nodes(), f = num_free_nodes();
  w.x_bar = rest_;
  w.x = rest_;
  w.force = Eigen::VectorXd::Zero(3 * n);
  w.rhs_base = Eigen::VectorXd::Zero(3 * f);
  w.rhs = w.u = Eigen::VectorXd::Zero(3 * f);
  w.interface = w.interface_move_m = Eigen::VectorXd::Zero(3 * interface_nodes_.size());
  w.product_in_f = w.product_out_f = Eigen::VectorXf::Zero(3 * interface_nodes_.size());
  if (factor_) w.factor_work = factor_->MakeWorkspace();
  return w;
}

Eigen::MatrixXd GroupSystem::InterfaceCompliance() const {
  if (interface_nodes_.empty()) return Eigen::MatrixXd();
  Eigen::MatrixXd f = factor_->TailInverse();
  return 0.5 * (f + f.transpose());
}

void GroupSystem::Prepare(const Eigen::VectorXd& global_x, const Eigen::VectorXd& global_v,
                          double load_scale, const Eigen::VectorXd* contact_force_n,
                          int rotation_iterations, GroupWork* w) const {
  const double dt = timestep_s_;
  const double c = mass_coefficient_;
  // Paper eq. (6): x_bar = x + dt/(1 + dt alpha) v + dt^2/(1 + dt alpha) M^-1 f_ext.
  Vec3 centre = Vec3::Zero();
  for (int i = 0; i < num_nodes(); ++i) {
    const int g = nodes_[i];
    if (free_index_[i] < 0) {
      NodeOf(w->x_bar, i) = NodeOf(rest_, i);
    } else {
      NodeOf(w->x_bar, i) =
          NodeOf(global_x, g) + (dt / c) * NodeOf(global_v, g) +
          (load_scale * dt * dt / (c * mass_kg_[i])) * NodeOf(external_force_n_, i);
      // The copy's mass share of the node's contact force accelerates it as the whole node.
      if (contact_force_n)
        NodeOf(w->x_bar, i) += (dt * dt / (c * global_mass_kg_[i])) * NodeOf(*contact_force_n, g);
    }
    centre += mass_kg_[i] * NodeOf(w->x_bar, i);
  }
  centre /= mass_kg_.sum();

  // A = sum_i (x_bar_i - x_cm) w_i^T (RotationFit; shape matching's A_pq for the paper's
  // weights), R = rotation of A. The centre changes nothing (sum_i w_i = 0) but keeps a body far
  // from the origin free of round-off.
  Mat3 apq = Mat3::Zero();
  for (int i = 0; i < num_nodes(); ++i) {
    apq.noalias() +=
        rotation_scale_[i] * (NodeOf(w->x_bar, i) - centre) * rotation_weight_[i].transpose();
  }
  w->rotation_iterations = ExtractRotation(apq, rotation_iterations, &w->rotation);
  if (w->rotation_iterations == rotation_iterations) {
    // Not converged from the warm start (a large jump, or an elongated group whose A_pq is
    // badly conditioned): take the exact polar rotation, which maximises the same tr(R^T A).
    w->rotation = Eigen::Quaterniond(PolarRotation(apq));
  }
  const Mat3 r = w->rotation.toRotationMatrix();

  // The constant-force part of the right-hand side for u (see the header).
  for (int f = 0; f < num_free_nodes(); ++f) {
    const int i = free_nodes_[f];
    w->rhs_base.segment<3>(3 * f).noalias() =
        (c * mass_kg_[i]) * (r.transpose() * NodeOf(w->x_bar, i) - NodeOf(rest_, i));
  }
  for (const FixedCoupling& fc : fixed_coupling_) {
    const Vec3 rest = NodeOf(rest_, fc.local);
    w->rhs_base.segment<3>(3 * fc.free_node).noalias() -= fc.block * (r.transpose() * rest - rest);
  }
}

void GroupSystem::AssembleRhs(GroupWork* w) const {
  const Mat3 r = w->rotation.toRotationMatrix();
  const double dt2 = timestep_s_ * timestep_s_;
  for (int f = 0; f < num_free_nodes(); ++f) {
    w->rhs.segment<3>(3 * f).noalias() =
        w->rhs_base.segment<3>(3 * f) + dt2 * (r.transpose() * NodeOf(w->force, free_nodes_[f]));
  }
}

void GroupSystem::ToWorld(const Mat3& r, int local, const Eigen::VectorXd& u, int free,
                          GroupWork* w) const {
  // Paper eq. (10): x = R y = R (X + u).
  NodeOf(w->x, local).noalias() = r * (NodeOf(rest_, local) + u.segment<3>(3 * free));
}

void GroupSystem::Solve(GroupWork* w) const {
  if (num_free_nodes() == 0) return;  // x stays at rest
  AssembleRhs(w);
  factor_->Solve(w->rhs, &w->u, &w->factor_work);
  const Mat3 r = w->rotation.toRotationMatrix();
  for (int f = 0; f < num_free_nodes(); ++f) ToWorld(r, free_nodes_[f], w->u, f, w);
}

void GroupSystem::SolveInterface(const PackedSymmetricMatrix<float>& compliance,
                                 GroupWork* w) const {
  if (num_free_nodes() == 0) return;
  AssembleRhs(w);
  factor_->ForwardBeforeTail(w->rhs, &w->factor_work);
  factor_->TailOfForward(&w->interface, &w->factor_work);
  w->product_in_f = w->interface.cast<float>();
  compliance.Multiply(w->product_in_f, &w->product_out_f);
  w->interface = w->product_out_f.cast<double>();
  const Mat3 r = w->rotation.toRotationMatrix();
  for (size_t k = 0; k < interface_nodes_.size(); ++k)
    ToWorld(r, interface_nodes_[k], w->interface, static_cast<int>(k), w);
}

void GroupSystem::FinishWithInterfaceMove(GroupWork* w) const {
  if (num_free_nodes() == 0) return;
  const Mat3 r = w->rotation.toRotationMatrix();
  for (size_t k = 0; k < interface_nodes_.size(); ++k)
    w->interface.segment<3>(3 * k) += r.transpose() * w->interface_move_m.segment<3>(3 * k);
  factor_->BackwardGivenTail(w->interface, &w->u, &w->factor_work);
  for (int f = 0; f < num_free_nodes(); ++f) ToWorld(r, free_nodes_[f], w->u, f, w);
}

void GroupSystem::UnitResponse(int local, GroupWork* w, Eigen::Ref<Eigen::MatrixXf> out) const {
  out.setZero();
  const int free = free_index_[local];
  if (free < 0) return;
  for (int d = 0; d < 3; ++d) {
    w->rhs.setZero();
    w->rhs[3 * free + d] = 1.0;
    factor_->Solve(w->rhs, &w->u, &w->factor_work);
    for (int f = 0; f < num_free_nodes(); ++f)
      out.block<3, 1>(3 * free_nodes_[f], d) = w->u.segment<3>(3 * f).cast<float>();
  }
}

}  // namespace hapfem
