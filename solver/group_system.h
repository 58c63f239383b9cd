#pragma once
// One group of the grouped corotated FEM ([Local Volume FEM], DESIGN.md section 3.2): its node
// copies, lumped masses and constant implicit-Euler system, written for y = R^T x^{i+1}:
//   A_j y = (1 + dt alpha) M_j R_j^T x_bar + dt^2 K_j X_j + dt^2 R_j^T f_c,     x^{i+1} = R_j y
//   A_j   = (1 + dt alpha) M_j + dt^2 K_j    (fixed DOFs removed; factored once, at load)
// This is eq. (9)-(10) of the paper multiplied by (M + C'): K_j annihilates translations, so
// the centre-of-mass terms drop out, and R^T M R = M for a lumped mass.
//
// [Local Volume FEM]: "Local Volume Based Corotated FEM" (../shared/paper/).

#include <memory>
#include <vector>

#include "solver/fem_model.h"
#include "solver/sparse_cholesky.h"

namespace hapfem {

/// Per-step data of one group, owned by the solver and sized at construction.
struct GroupWork {
  Eigen::VectorXd x_bar;     // predicted positions, m, (3 * nodes), world
  Eigen::VectorXd x;         // solved positions, m, (3 * nodes), world
  Eigen::VectorXd force;     // constraint force on each copy, N, (3 * nodes), world
  Eigen::VectorXd rhs_base;  // right-hand side without the constraint force, (3 * free nodes)
  Eigen::VectorXd rhs, y;    // (3 * free nodes)
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // R_j, warm start
  int rotation_iterations = 0;
};

class GroupSystem {
 public:
  /// Builds the group of the given tets (global indices) and factors A_j.
  /// @throws std::runtime_error if A_j cannot be factored (it is SPD for valid input).
  GroupSystem(const FemModel& model, const std::vector<int>& tets, double timestep_s);

  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  int num_free_nodes() const { return static_cast<int>(free_nodes_.size()); }
  /// Global node of each local copy.
  const std::vector<int>& nodes() const { return nodes_; }
  /// Lumped mass of each copy from this group's tets, kg.
  const Eigen::VectorXd& mass_kg() const { return mass_kg_; }
  /// Free index of a local node, or -1 if fixed.
  int free_index(int local) const { return free_index_[local]; }

  GroupWork MakeWork() const;

  /// Steps 1-3 of DESIGN.md 3.2 for this group: prediction with external forces (paper eq. 6),
  /// one rotation by shape matching ([4] of the paper: Mueller et al. 2005), warm-started,
  /// and the constant-force part of the right-hand side. Realtime-safe.
  /// @param load_scale multiplies the external force (1: the model's loads).
  void Prepare(const Eigen::VectorXd& global_x, const Eigen::VectorXd& global_v, double load_scale,
               int rotation_iterations, GroupWork* work) const;

  /// Solves for the group's positions with the constraint forces in work->force
  /// (paper eq. 11): y = A_j^-1 (rhs_base + dt^2 R^T f_c), x = R y; fixed copies at rest.
  /// Realtime-safe.
  void Solve(GroupWork* work) const;

  /// y = A_j^-1 b over the free DOFs, through the Cholesky factor. Realtime-safe; y must not
  /// alias b. Not for concurrent calls on one group (the factor's workspace is shared).
  void SolveFree(const Eigen::VectorXd& b, Eigen::VectorXd* y) const;

 private:
  double timestep_s_;
  double mass_coefficient_;  // 1 + dt alpha
  std::vector<int> nodes_;
  std::vector<int> free_index_;
  std::vector<int> free_nodes_;  // local index of each free node
  Eigen::VectorXd mass_kg_;
  Eigen::VectorXd rest_;              // X_j, m, (3 * nodes)
  Vec3 rest_centre_;                  // X_cm,j
  Eigen::VectorXd external_force_n_;  // gravity on the copy's mass + its share of nodal forces
  Eigen::VectorXd stiffness_rest_;    // dt^2 (K_j X_j) on the free DOFs, N s^2 / ... (kg m)
  struct FixedCoupling {
    int free_node;  // free index of the row
    int local;      // fixed local node of the column
    Mat3 block;     // dt^2 K_j block (free, fixed), kg
  };
  std::vector<FixedCoupling> fixed_coupling_;
  std::unique_ptr<SparseCholesky> factor_;  // of A_j; null when every node is fixed
};

}  // namespace hapfem
