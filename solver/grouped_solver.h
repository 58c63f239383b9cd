#pragma once
// The grouped corotated FEM of [Local Volume FEM] (see group_system.h): the body is split into
// groups, each with one rotation and a constant prefactored system, and the copies of nodes
// shared by several groups are bound together by constraint forces found within the step.
//
// Two bind modes (docs/SOLVER.md explains the choice):
// - faithful: the paper's eq. (11)-(12), f_c += k (mean of the copies - x_copy), starting from
//   zero every step, with k and the iteration count from the config. Converges only for
//   k dt^2 lambda_max(Q G Q) < 2; the bounds are computed at load (bind_bounds()).
// - robust (default): the exact interface problem. With the interface compliance
//   F_j = B_j A_j^-1 B_j^T of every group precomputed at load, the gaps depend linearly on the
//   forces, g(lambda) = g0 + S lambda with S = B G B^T symmetric positive definite, and
//   conjugate gradients on S find the forces that close them: no coefficient, monotone in the
//   S-norm so it cannot diverge, warm-started from the last step's forces and block-Jacobi
//   preconditioned. Each group needs one solve per step, in two halves: the forward
//   substitution and the interface positions before the bind, the back-substitution of the
//   rest after it, for the interface positions the bind's products give (the interface DOFs
//   are ordered last in each factor).
// After the bind, every shared node takes the mass-weighted mean of its copies (the paper's
// final position and velocity correction), which conserves linear momentum.
//
// One group means one rotation for the whole body (shape matching of all nodes): right for
// rigid motion and small deformation, not for bending, where more groups are needed.

#include <cstdint>
#include <memory>
#include <vector>

#include "solver/body_state.h"
#include "solver/fem_model.h"
#include "solver/group_system.h"
#include "solver/packed_symmetric_matrix.h"
#include "solver/partition.h"
#include "solver/rotation_spread.h"
#include "solver/worker_pool.h"

namespace hapfem {

enum class BindMode { kRobust, kFaithful };

struct GroupedSolverSettings {
  double timestep_s = 1e-3;  // s, > 0
  PartitionSettings partition;
  BindMode bind_mode = BindMode::kRobust;
  double bind_coefficient_n_per_m = 0.0;  // faithful: k of eq. (12), N/m, > 0 (no default)
  int bind_iterations = 10;               // faithful: bind updates per step, >= 0
  double gap_tolerance_rel = 2e-7;        // robust: stop when every gap <= this x object size
  int robust_max_iterations = 50;         // robust: interface CG iterations per step, >= 1
  int rotation_iterations = 20;           // rotation-fit iterations, >= 1
  RotationFit rotation_fit = RotationFit::kShapeMatching;
  int threads = 1;          // worker threads incl. the caller, >= 1
  bool pin_threads = true;  // pin each worker to its own CPU where allowed
  // Of every A_j: single halves the bytes the substitutions stream (docs/PERFORMANCE.md).
  FactorPrecision factor_precision = FactorPrecision::kSingle;
  double max_speed_m_per_s = 100.0;  // health: faster nodes mean a runaway, > 0
};

/// @throws ValidationError naming the key (scene config names: grouped_solver.*, groups.*,
///         damping.beta_s, which must be 0 here).
void ValidateGroupedSolverSettings(const GroupedSolverSettings& settings, const FemModel& model);

/// Stability bounds on the faithful bind coefficient k, N/m.
struct BindBounds {
  double sufficient_n_per_m = 0.0;     // 2 / (dt^2 max_j lambda_max(F_j)): safe at any rotation
  double sharp_at_rest_n_per_m = 0.0;  // 2 / (dt^2 lambda_max(Q G Q)) with every R_j = I
};

enum class GroupedOutcome {
  kOk,
  kReset,  // NaN/Inf or a runaway speed: the body was reset to rest
};

struct GroupedStepReport {
  GroupedOutcome outcome = GroupedOutcome::kOk;
  int bind_iterations = 0;  // updates (faithful) or CG iterations (robust)
  double gap_m = 0.0;       // largest distance between copies of a shared node, m
  int rotation_iterations_max = 0;
};

class GroupedSolver {
 public:
  /// Partitions the mesh, builds and factors every group, precomputes the interface
  /// compliances and the bind bounds. @param model must outlive the solver.
  /// @throws ValidationError for bad settings or an impossible partition.
  GroupedSolver(const FemModel* model, const GroupedSolverSettings& settings);
  ~GroupedSolver();

  /// Advances the state by one time step. Realtime-safe: allocates nothing, takes no lock.
  /// Never leaves NaN in the state: on trouble it resets the body to rest (counted).
  GroupedStepReport Step(BodyState* state) noexcept;

  const GroupedSolverSettings& settings() const { return settings_; }
  int num_groups() const { return static_cast<int>(groups_.size()); }
  const std::vector<int>& group_of_tet() const { return group_of_tet_; }
  const std::vector<GroupSummary>& group_summary() const { return summary_; }
  /// Puts the body at rest and forgets every warm start (constraint forces, rotations), so
  /// that the following steps are those of a solver just built. Realtime-safe.
  void ResetToRest(BodyState* state);
  /// Scales the model's external loads from the next step on (1 by default). Realtime-safe.
  void set_load_scale(double scale) { load_scale_ = scale; }
  /// Forces on the nodes (contact), N, (3 * num_nodes), world, applied in every following step
  /// until changed; null (the default) for none. Not owned: must outlive its use. Realtime-safe.
  void set_contact_forces(const Eigen::VectorXd* forces_n) { contact_force_n_ = forces_n; }
  const BindBounds& bind_bounds() const { return bounds_; }
  /// Diagonal of the rest bounding box, m: the scale of the gap tolerances.
  double object_size_m() const { return object_size_m_; }
  int64_t resets() const { return resets_; }
  /// True when the worker threads are pinned to CPUs (false with one thread).
  bool threads_pinned() const { return pool_->pinned(); }
  /// The accuracy indicator (rotation_spread.h): the largest angle between an element's rotation
  /// and its group's R_j over the last complete pass through the elements, rad. Each step
  /// measures kSpreadTetsPerStep elements, so a pass takes num_tets / 16 steps (0.77 s for
  /// 12,288 tets at 1 kHz); 0 before the first pass and after a reset. Realtime-safe.
  double rotation_spread_rad() const { return spread_passes_.last_pass_max_rad(); }
  /// Elements the indicator measures per step: 16 polar decompositions, about 12 us here
  /// (0.73 us each), 2 % of the 12,288-tet step.
  static constexpr int kSpreadTetsPerStep = 16;
  /// R_j of group g from the last step (identity before the first and after a reset).
  const Eigen::Quaterniond& group_rotation(int g) const { return work_[g].rotation; }
  /// A group's constant system (benchmarks time its bare substitution: the floor).
  const GroupSystem& group(int g) const { return *groups_[g]; }

 private:
  struct SharedNode {
    int global;
    int first_copy;
    int count;
  };
  struct Copy {
    int group;
    int local;  // local node in the group
    int slot;   // row block of the group's interface compliance
  };

  static void PrepareAndSolveTask(void* self, int group);
  static void SolveTask(void* self, int group);
  static void FinishTask(void* self, int group);
  static void InterfaceProductTask(void* self, int group);
  static void CombineOwnNodesTask(void* self, int group);
  // Builds the copies and slots and returns every group's interface compliance F_j.
  std::vector<Eigen::MatrixXd> BuildInterface();
  void ComputeBounds(const std::vector<Eigen::MatrixXd>& compliance);
  void GatherCopyPositions();
  double MaxGap() const;
  int BindFaithful();
  int BindRobust();
  int SolveInterfaceForces(double tolerance);
  void UpdateInterfacePreconditioner();
  // Adds the constraint forces B^T lambda to the copies' forces (B^T lambda stays in copy_force_).
  void AddConstraintForces(const std::vector<Vec3>& lambda);
  // Per-copy forces B^T lambda / per-constraint gaps B x (vectors indexed by copy).
  void ToCopyForces(const std::vector<Vec3>& lambda, std::vector<Vec3>* forces) const;
  void ToGaps(const std::vector<Vec3>& x, std::vector<Vec3>* gaps) const;
  static Vec3 MeanOfCopies(const SharedNode& s, const std::vector<Vec3>& x);
  void Precondition(const std::vector<Vec3>& r, std::vector<Vec3>* z) const;
  // q = S p for constraint vectors indexed by copy (entry of each node's first copy unused).
  void ApplyInterface(const std::vector<Vec3>& p, std::vector<Vec3>* q);
  // The nodes from their copies, into `state` (after GatherCopyPositions). @return healthy.
  bool Combine(BodyState* state);
  // Puts node `node` of `state` at x with v = (x - its position) / dt. @return whether x is
  // finite and v within the health bound.
  bool MoveNode(int node, const Vec3& x, BodyState* state) const;
  void MeasureRotationSpread(const Eigen::VectorXd& x);

  const FemModel* model_;
  GroupedSolverSettings settings_;
  std::vector<int> group_of_tet_;
  std::vector<GroupSummary> summary_;
  std::vector<std::unique_ptr<GroupSystem>> groups_;
  std::vector<SharedNode> shared_;
  std::vector<Copy> copies_;
  std::vector<std::vector<int>> group_copies_;  // copy index of each slot, per group
  // Per group, (local, global) of the nodes whose position is its copy's: the nodes no other
  // group binds to it (a fixed node of several groups goes to the first, all copies at rest).
  std::vector<std::vector<std::pair<int, int>>> own_nodes_;
  // F_j in single precision (its lower triangle, packed_symmetric_matrix.h) for the interface
  // positions F_j c, and for the CG's products without kHalfProducts (docs/PERFORMANCE.md).
  std::vector<PackedSymmetricMatrix<float>> interface_f_;
  // F_j in half precision for the CG's products where the CPU converts half (kHalfProducts;
  // empty otherwise, and the CG takes interface_f_): they move the copies by the step's change
  // of the constraint forces only, a few um, so half's 2^-11 relative error is below a
  // nanometre, while F_j c, the interface positions themselves, keeps float. The CG itself runs
  // in double.
  std::vector<PackedSymmetricMatrix<Eigen::half>> interface_half_;
  BindBounds bounds_;
  double object_size_m_ = 0.0;
  int64_t resets_ = 0;
  double load_scale_ = 1.0;
  const Eigen::VectorXd* contact_force_n_ = nullptr;
  std::unique_ptr<WorkerPool> pool_;
  RotationSpreadPasses spread_passes_;

  // Per-step scratch, sized at construction.
  std::vector<GroupWork> work_;
  BodyState* stepping_ = nullptr;           // the state being stepped, for the tasks
  std::vector<uint8_t> own_nodes_healthy_;  // per group, from CombineOwnNodesTask
  std::vector<Vec3> copy_x_, lambda_, residual_, direction_, q_, product_, copy_force_,
      preconditioned_;
  std::vector<Vec3> predicted_;        // last step's change of lambda, extrapolated into this step
  std::vector<Vec3> copy_move_;        // G B^T lambda: each copy's move by this step's lambda, m
  std::vector<Mat3> copy_compliance_;  // F_j's diagonal block of each copy, s^2/kg
  std::vector<Mat3> preconditioner_;   // inverse diagonal blocks of S, per constraint
  std::vector<Mat3> group_rotation_;   // R_j of each group as a matrix, for the bind's CG
};

}  // namespace hapfem
