#pragma once
// One group of the grouped corotated FEM ([Local Volume FEM], docs/SOLVER.md): its node
// copies, lumped masses and constant implicit-Euler system, written for y = R^T x^{i+1}:
//   A_j y = (1 + dt alpha) M_j R_j^T x_bar + dt^2 K_j X_j + dt^2 R_j^T f_c,     x^{i+1} = R_j y
//   A_j   = (1 + dt alpha) M_j + dt^2 K_j    (fixed DOFs removed; factored once, at load)
// This is eq. (9)-(10) of the paper multiplied by (M + C'): K_j annihilates translations, so
// the centre-of-mass terms drop out, and R^T M R = M for a lumped mass. The system is solved
// for the displacement u = y - X_j, which is small next to y, so that a single-precision factor
// loses digits of the deformation only:
//   A_j u = (1 + dt alpha) M_j (R_j^T x_bar - X_j) + dt^2 K_fc (X_c - R_j^T X_c) + dt^2 R_j^T f_c
// with K_fc the coupling of free rows to fixed copies (A_j X_j = (1 + dt alpha) M_j X_j +
// dt^2 K_j X_j on the free rows, and K_j X_j = K_ff X_f + K_fc X_c).
//
// [Local Volume FEM]: "Local Volume Based Corotated FEM".

#include <memory>
#include <vector>

#include "solver/block_sparse_matrix.h"
#include "solver/fem_model.h"
#include "solver/packed_symmetric_matrix.h"
#include "solver/sparse_cholesky.h"

namespace hapfem {

/// A_j = (1 + dt alpha) M_j + dt^2 K_j over every node of a group's local mesh (local tet e is
/// the model's tet tets[e]), with the copies' lumped masses from the group's tets, kg.
BlockSparseMatrix3 AssembleGroupSystem(const FemModel& model, const TetMesh& local_mesh,
                                       const std::vector<int>& tets, double timestep_s,
                                       Eigen::VectorXd* mass_kg);

/// How a group's one rotation R_j is fitted to its nodes' positions x: the rotation of
/// A = sum_i (x_i - x_cm) w_i^T over its copies, with rest weights w_i (sum_i w_i = 0).
enum class RotationFit {
  /// w_i = m_i (X_i - X_cm): shape matching, the paper's choice ([4] of the paper: Mueller et
  /// al. 2005).
  kShapeMatching,
  /// w_i = sum_e V_e grad N_i^e over the group's tets: A = sum_e V_e F_e, the group's volume
  /// integral of the deformation gradient, whose rotation is an element's own polar rotation
  /// for a group of one element (shape matching's is not under strain: R of F J, J the tet's
  /// inertia). docs/SOLVER.md, "Group rotation".
  kDeformationGradient,
};

/// Per-step data of one group, owned by the solver and sized at construction.
struct GroupWork {
  Eigen::VectorXd x_bar;      // predicted positions, m, (3 * nodes), world
  Eigen::VectorXd x;          // solved positions, m, (3 * nodes), world
  Eigen::VectorXd force;      // constraint force on each copy, N, (3 * nodes), world
  Eigen::VectorXd rhs_base;   // right-hand side without the constraint force, (3 * free nodes)
  Eigen::VectorXd rhs, u;     // right-hand side and solution u = y - X, (3 * free nodes)
  Eigen::VectorXd interface;  // u at the interface nodes (3 * interface nodes), group frame
  // Scratch of the products with F_j (3 * interface nodes, float), SolveInterface's and the
  // bind's (GroupedSolver), which never overlap.
  Eigen::VectorXf product_in_f, product_out_f;
  Eigen::VectorXd interface_move_m;  // the bind's move of each interface copy, m, world
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // R_j, warm start
  int rotation_iterations = 0;
  SparseCholesky::Workspace factor_work;  // the substitutions' state (A_j's factor only read)
};

class GroupSystem {
 public:
  /// Builds the group of the given tets (global indices) and factors A_j, with the DOFs of its
  /// interface nodes (global indices, ascending; free nodes the group shares) ordered last.
  /// @throws std::runtime_error if A_j cannot be factored (it is SPD for valid input).
  GroupSystem(const FemModel& model, const std::vector<int>& tets,
              const std::vector<int>& interface_nodes, double timestep_s, FactorPrecision precision,
              RotationFit rotation_fit);

  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  int num_free_nodes() const { return static_cast<int>(free_nodes_.size()); }
  /// Global node of each local copy.
  const std::vector<int>& nodes() const { return nodes_; }
  /// Local index of each global node (-1 for a node the group does not use).
  int local_of(int global) const;
  /// Local index of each interface node, in the order given at construction.
  const std::vector<int>& interface_nodes() const { return interface_nodes_; }
  /// Lumped mass of each copy from this group's tets, kg.
  const Eigen::VectorXd& mass_kg() const { return mass_kg_; }
  /// The factor of A_j (benchmarks time its bare substitution: the floor); null when every
  /// node is fixed.
  const SparseCholesky* factor() const { return factor_.get(); }

  GroupWork MakeWork() const;

  /// The interface compliance F_j = B_j A_j^-1 B_j^T in the group frame, 1/kg, (3 s)^2 for s
  /// interface nodes. Load time.
  Eigen::MatrixXd InterfaceCompliance() const;

  /// Steps 1-3 of docs/SOLVER.md for this group: prediction with external forces (paper eq. 6),
  /// one rotation fitted to the prediction (RotationFit), warm-started, and the constant-force
  /// part of the right-hand side. Realtime-safe.
  /// @param load_scale multiplies the external force (1: the model's loads).
  /// @param contact_force_n per-step forces on the global nodes (contact), N, (3 * global
  ///        nodes), world; null for none. Each copy takes its mass share, like the loads.
  void Prepare(const Eigen::VectorXd& global_x, const Eigen::VectorXd& global_v, double load_scale,
               const Eigen::VectorXd* contact_force_n, int rotation_iterations,
               GroupWork* work) const;

  /// Solves for the group's positions with the constraint forces in work->force
  /// (paper eq. 11): y = A_j^-1 (rhs_base + dt^2 R^T f_c), x = R y; fixed copies at rest.
  /// Realtime-safe.
  void Solve(GroupWork* work) const;

  /// The same solve in two halves around a change of the interface forces, at the cost of one
  /// solve. First half: the forward substitution before the interface block and the positions
  /// of the interface nodes only (into work->x), as `compliance` (this group's
  /// InterfaceCompliance(), packed) times what the substitution leaves on the interface DOFs:
  /// one pass over F_j instead of two over the factor's dense interface triangle.
  /// Realtime-safe.
  void SolveInterface(const PackedSymmetricMatrix<float>& compliance, GroupWork* work) const;
  /// Columns of A_j^-1 for copy `local`, scattered to every copy: rows 3i..3i+2 of `out`
  /// ((3 * num_nodes) x 3) are the block (A_j^-1)_(i, local), 1/kg, in the group frame (zero
  /// for fixed copies, and all zero when `local` is fixed). The contact uses them: a force f
  /// (world) on the copy moves copy i by dt^2 R_j (A_j^-1)_(i, local) R_j^T f within a step.
  /// Uses work->rhs and work->u as scratch. Realtime-safe.
  void UnitResponse(int local, GroupWork* work, Eigen::Ref<Eigen::MatrixXf> out) const;

  /// Second half, after the caller put into work->interface_move_m how far the change of the
  /// interface forces moves each interface copy (world, m; the interface compliance times the
  /// change, which the bind computes anyway): the rest of the solve for those interface
  /// positions, without substituting the interface block again (work->force is not touched).
  /// Realtime-safe.
  void FinishWithInterfaceMove(GroupWork* work) const;

 private:
  void AssembleRhs(GroupWork* work) const;
  void ToWorld(const Mat3& r, int local, const Eigen::VectorXd& u, int free, GroupWork* work) const;

  double timestep_s_;
  double mass_coefficient_;  // 1 + dt alpha
  std::vector<int> nodes_;
  std::vector<int> free_index_;
  std::vector<int> free_nodes_;       // local index of each free node
  std::vector<int> interface_nodes_;  // local index of each interface node
  Eigen::VectorXd mass_kg_;
  Eigen::VectorXd global_mass_kg_;  // lumped mass of each copy's global node, kg
  Eigen::VectorXd rest_;            // X_j, m, (3 * nodes)
  // w_i of RotationFit = rotation_scale_[i] * rotation_weight_[i], per copy.
  std::vector<double> rotation_scale_;
  std::vector<Vec3> rotation_weight_;
  Eigen::VectorXd external_force_n_;  // gravity on the copy's mass + its share of nodal forces
  struct FixedCoupling {
    int free_node;  // free index of the row
    int local;      // fixed local node of the column
    Mat3 block;     // dt^2 K_j block (free, fixed), kg
  };
  std::vector<FixedCoupling> fixed_coupling_;
  std::unique_ptr<SparseCholesky> factor_;  // of A_j; null when every node is fixed
};

}  // namespace hapfem
