#include "solver/grouped_solver.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "solver/validation.h"

namespace hapfem {
namespace {

// Power iterations for the sharp bind bound at load time (converges to a few digits; the
// bound is reported, not used by the robust mode).
constexpr int kPowerIterations = 300;

double MaxNorm(const std::vector<Vec3>& v) {
  double m = 0.0;
  for (const Vec3& e : v) m = std::max(m, e.norm());
  return m;
}

double Dot(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i].dot(b[i]);
  return s;
}

}  // namespace

void ValidateGroupedSolverSettings(const GroupedSolverSettings& s, const FemModel& model) {
  RequireValue(s.timestep_s > 0, "time.timestep_s", s.timestep_s, "> 0");
  RequireValue(model.damping().beta_s == 0.0, "damping.beta_s", model.damping().beta_s,
               "0 for the grouped solver (C = alpha M keeps A_j constant)");
  if (s.bind_mode == BindMode::kFaithful) {
    RequireValue(s.bind_coefficient_n_per_m > 0, "grouped_solver.bind_coefficient_n_per_m",
                 s.bind_coefficient_n_per_m, "> 0 in faithful mode");
  }
  RequireValue(s.bind_iterations >= 0, "grouped_solver.bind_iterations", s.bind_iterations, ">= 0");
  RequireValue(s.gap_tolerance_rel > 0 && s.gap_tolerance_rel < 1,
               "grouped_solver.gap_tolerance_rel", s.gap_tolerance_rel, "in (0, 1)");
  RequireValue(s.robust_max_iterations >= 1, "grouped_solver.robust_max_iterations",
               s.robust_max_iterations, ">= 1");
  RequireValue(s.rotation_iterations >= 1, "grouped_solver.rotation_iterations",
               s.rotation_iterations, ">= 1");
  RequireValue(s.threads >= 1 && s.threads <= 256, "grouped_solver.threads", s.threads,
               "in [1, 256]");
  RequireValue(s.max_speed_m_per_s > 0, "grouped_solver.max_speed_m_per_s", s.max_speed_m_per_s,
               "> 0");
}

GroupedSolver::GroupedSolver(const FemModel* model, const GroupedSolverSettings& settings)
    : model_(model), settings_(settings), spread_passes_(model->mesh().num_tets()) {
  ValidateGroupedSolverSettings(settings, *model);
  const TetMesh& mesh = model->mesh();
  group_of_tet_ = PartitionTets(mesh, settings.partition);
  const int num_groups = settings.partition.groups;
  summary_ = SummarizeGroups(mesh, group_of_tet_, num_groups);
  object_size_m_ = (mesh.bounds_max() - mesh.bounds_min()).norm();

  // Interface nodes of each group, ascending: free nodes used by the tets of more than one group.
  std::vector<std::vector<int>> tets(num_groups), interface(num_groups);
  for (int t = 0; t < mesh.num_tets(); ++t) tets[group_of_tet_[t]].push_back(t);
  const std::vector<std::vector<int>> groups_of = GroupsOfNodes(mesh, group_of_tet_);
  for (int v = 0; v < model->num_nodes(); ++v) {
    if (groups_of[v].size() < 2 || model->is_fixed()[v]) continue;
    for (int g : groups_of[v]) interface[g].push_back(v);
  }
  groups_.reserve(num_groups);
  for (int g = 0; g < num_groups; ++g) {
    groups_.push_back(std::make_unique<GroupSystem>(
        *model, tets[g], interface[g], settings.timestep_s, settings.factor_precision,
        settings.rotation_fit));
    work_.push_back(groups_.back()->MakeWork());
  }

  // F_j in double serves the bounds and the preconditioner's blocks; the step keeps floats.
  const std::vector<Eigen::MatrixXd> compliance = BuildInterface();
  ComputeBounds(compliance);
  for (const Eigen::MatrixXd& f : compliance) {
    interface_f_.emplace_back(f);
    if constexpr (kHalfProducts) interface_half_.emplace_back(f);
  }
  std::vector<uint8_t> taken(model->num_nodes(), 0);
  for (const SharedNode& shared : shared_) taken[shared.global] = 1;
  own_nodes_.assign(num_groups, {});
  for (int g = 0; g < num_groups; ++g) {
    for (int local = 0; local < groups_[g]->num_nodes(); ++local) {
      const int global = groups_[g]->nodes()[local];
      if (!taken[global]) own_nodes_[g].push_back({local, global});
      taken[global] = 1;
    }
  }
  own_nodes_healthy_.assign(num_groups, 1);
  group_rotation_.assign(num_groups, Mat3::Identity());
  pool_ = std::make_unique<WorkerPool>(settings.threads, settings.pin_threads);
}

GroupedSolver::~GroupedSolver() = default;

std::vector<Eigen::MatrixXd> GroupedSolver::BuildInterface() {
  // The copies of every interface node, node by node in ascending order; a group's copies then
  // come in the order of its interface_nodes() (ascending too), which is its slot order.
  const int count = num_groups();
  std::vector<std::vector<std::pair<int, int>>> copies_of(model_->num_nodes());  // (group, local)
  for (int g = 0; g < count; ++g)
    for (int local : groups_[g]->interface_nodes())
      copies_of[groups_[g]->nodes()[local]].push_back({g, local});
  group_copies_.assign(count, {});
  for (int node = 0; node < model_->num_nodes(); ++node) {
    if (copies_of[node].empty()) continue;
    shared_.push_back(
        {node, static_cast<int>(copies_.size()), static_cast<int>(copies_of[node].size())});
    for (auto [g, local] : copies_of[node]) {
      copies_.push_back({g, local, static_cast<int>(group_copies_[g].size())});
      group_copies_[g].push_back(static_cast<int>(copies_.size()) - 1);
    }
  }
  std::vector<Eigen::MatrixXd> compliance(count);
  for (int g = 0; g < count; ++g) compliance[g] = groups_[g]->InterfaceCompliance();
  const size_t n = copies_.size();
  copy_x_.assign(n, Vec3::Zero());
  lambda_ = residual_ = direction_ = q_ = product_ = copy_force_ = preconditioned_ = predicted_ =
      copy_move_ = copy_x_;
  copy_compliance_.assign(n, Mat3::Zero());
  preconditioner_.assign(n, Mat3::Zero());  // zero for each node's first copy (no constraint)
  for (int g = 0; g < count; ++g)
    for (size_t k = 0; k < group_copies_[g].size(); ++k)
      copy_compliance_[group_copies_[g][k]] = compliance[g].block<3, 3>(3 * k, 3 * k);
  return compliance;
}

void GroupedSolver::ComputeBounds(const std::vector<Eigen::MatrixXd>& compliance) {
  const double dt2 = settings_.timestep_s * settings_.timestep_s;
  double largest = 0.0;
  for (const Eigen::MatrixXd& f : compliance) {
    if (f.size() == 0) continue;
    largest =
        std::max(largest, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(f, Eigen::EigenvaluesOnly)
                              .eigenvalues()
                              .maxCoeff());
  }
  if (largest == 0.0) return;  // one group, or nothing shared: no bind
  bounds_.sufficient_n_per_m = 2.0 / (dt2 * largest);

  // Power iteration on Q G Q (Q: subtract each node's mean over its copies) with R_j = I.
  std::vector<Vec3> v(copies_.size()), gv(copies_.size());
  for (size_t c = 0; c < v.size(); ++c)
    v[c] = Vec3(1.0 + 0.37 * c, -0.5 + 0.11 * (c % 7), 0.3 * (c % 3));
  const auto project = [&](std::vector<Vec3>* x) {
    for (const SharedNode& s : shared_) {
      const Vec3 mean = MeanOfCopies(s, *x);
      for (int c = 0; c < s.count; ++c) (*x)[s.first_copy + c] -= mean;
    }
  };
  std::vector<Eigen::VectorXd> slot_in(num_groups()), slot_out(num_groups());
  for (int g = 0; g < num_groups(); ++g)
    slot_in[g] = slot_out[g] = Eigen::VectorXd::Zero(compliance[g].rows());
  double eigenvalue = 0.0;
  for (int it = 0; it < kPowerIterations; ++it) {
    project(&v);
    const double norm = std::sqrt(Dot(v, v));
    if (norm == 0.0) break;
    for (Vec3& e : v) e /= norm;
    for (int g = 0; g < num_groups(); ++g) {
      for (size_t k = 0; k < group_copies_[g].size(); ++k)
        slot_in[g].segment<3>(3 * k) = v[group_copies_[g][k]];
      slot_out[g].noalias() = dt2 * compliance[g] * slot_in[g];
      for (size_t k = 0; k < group_copies_[g].size(); ++k)
        gv[group_copies_[g][k]] = slot_out[g].segment<3>(3 * k);
    }
    project(&gv);
    eigenvalue = Dot(v, gv);
    v = gv;
  }
  if (eigenvalue > 0) bounds_.sharp_at_rest_n_per_m = 2.0 / eigenvalue;
}

void GroupedSolver::PrepareAndSolveTask(void* self, int g) {
  auto* s = static_cast<GroupedSolver*>(self);
  s->groups_[g]->Prepare(s->stepping_->positions_m, s->stepping_->velocities_m_per_s,
                         s->load_scale_, s->contact_force_n_, s->settings_.rotation_iterations,
                         &s->work_[g]);
  if (s->settings_.bind_mode == BindMode::kFaithful) {
    s->groups_[g]->Solve(&s->work_[g]);
  } else {
    s->groups_[g]->SolveInterface(s->interface_f_[g], &s->work_[g]);
  }
}

void GroupedSolver::SolveTask(void* self, int g) {
  auto* s = static_cast<GroupedSolver*>(self);
  s->groups_[g]->Solve(&s->work_[g]);
}

void GroupedSolver::FinishTask(void* self, int g) {
  auto* s = static_cast<GroupedSolver*>(self);
  s->groups_[g]->FinishWithInterfaceMove(&s->work_[g]);
}

void GroupedSolver::GatherCopyPositions() {
  for (size_t c = 0; c < copies_.size(); ++c)
    copy_x_[c] = NodeOf(work_[copies_[c].group].x, copies_[c].local);
}

double GroupedSolver::MaxGap() const {
  double gap = 0.0;
  for (const SharedNode& s : shared_)
    for (int a = 0; a < s.count; ++a)
      for (int b = a + 1; b < s.count; ++b)
        gap = std::max(gap, (copy_x_[s.first_copy + a] - copy_x_[s.first_copy + b]).norm());
  return gap;
}

int GroupedSolver::BindFaithful() {
  // Paper eq. (12): each copy is pulled toward the mean of the copies, k (mean - x_copy).
  if (shared_.empty()) return 0;  // one group (or nothing shared): nothing to bind
  const double k = settings_.bind_coefficient_n_per_m;
  for (int it = 0; it < settings_.bind_iterations; ++it) {
    GatherCopyPositions();
    for (const SharedNode& s : shared_) {
      const Vec3 mean = MeanOfCopies(s, copy_x_);
      for (int c = 0; c < s.count; ++c) {
        const Copy& copy = copies_[s.first_copy + c];
        NodeOf(work_[copy.group].force, copy.local) += k * (mean - copy_x_[s.first_copy + c]);
      }
    }
    pool_->Run(num_groups(), &SolveTask, this);
  }
  return settings_.bind_iterations;
}

void GroupedSolver::ApplyInterface(const std::vector<Vec3>& p, std::vector<Vec3>* q) {
  ToCopyForces(p, &copy_force_);
  // Displacements G f = dt^2 R_j F_j R_j^T f, group by group on the workers, into product_.
  pool_->Run(num_groups(), &InterfaceProductTask, this);
  // Gap changes B G B^T p.
  ToGaps(product_, q);
}

void GroupedSolver::InterfaceProductTask(void* self, int g) {
  // Writes only the entries of group g's copies in product_ (each copy is of one group).
  auto* s = static_cast<GroupedSolver*>(self);
  const std::vector<int>& slots = s->group_copies_[g];
  if (slots.empty()) return;
  const double dt2 = s->settings_.timestep_s * s->settings_.timestep_s;
  const Mat3& r = s->group_rotation_[g];
  Eigen::VectorXf& in = s->work_[g].product_in_f;
  Eigen::VectorXf& out = s->work_[g].product_out_f;
  for (size_t k = 0; k < slots.size(); ++k)
    in.segment<3>(3 * k) = (r.transpose() * s->copy_force_[slots[k]]).cast<float>();
  if constexpr (kHalfProducts) {
    s->interface_half_[g].Multiply(in, &out);
  } else {
    s->interface_f_[g].Multiply(in, &out);
  }
  for (size_t k = 0; k < slots.size(); ++k)
    s->product_[slots[k]].noalias() = dt2 * (r * out.segment<3>(3 * k).cast<double>());
}

void GroupedSolver::ToCopyForces(const std::vector<Vec3>& lambda, std::vector<Vec3>* f) const {
  // B^T lambda: +lambda_c on copy c, -sum lambda_c on each node's first copy.
  for (const SharedNode& s : shared_) {
    Vec3 sum = Vec3::Zero();
    for (int c = 1; c < s.count; ++c) {
      (*f)[s.first_copy + c] = lambda[s.first_copy + c];
      sum += lambda[s.first_copy + c];
    }
    (*f)[s.first_copy] = -sum;
  }
}

void GroupedSolver::ToGaps(const std::vector<Vec3>& x, std::vector<Vec3>* gaps) const {
  // B x: each copy minus its node's first copy (zero in the first copy's own entry).
  for (const SharedNode& s : shared_) {
    (*gaps)[s.first_copy].setZero();
    for (int c = 1; c < s.count; ++c)
      (*gaps)[s.first_copy + c] = x[s.first_copy + c] - x[s.first_copy];
  }
}

Vec3 GroupedSolver::MeanOfCopies(const SharedNode& s, const std::vector<Vec3>& x) {
  Vec3 mean = Vec3::Zero();
  for (int c = 0; c < s.count; ++c) mean += x[s.first_copy + c];
  return mean / s.count;
}

void GroupedSolver::UpdateInterfacePreconditioner() {
  // Block Jacobi: the 3x3 diagonal block of S for constraint (copy c - first copy 0) of a
  // node is dt^2 (R_c F_cc R_c^T + R_0 F_00 R_0^T).
  const double dt2 = settings_.timestep_s * settings_.timestep_s;
  for (const SharedNode& s : shared_) {
    const Mat3& r0 = group_rotation_[copies_[s.first_copy].group];
    const Mat3 g0 = r0 * copy_compliance_[s.first_copy] * r0.transpose();
    for (int c = 1; c < s.count; ++c) {
      const Mat3& rc = group_rotation_[copies_[s.first_copy + c].group];
      preconditioner_[s.first_copy + c] =
          (dt2 * (rc * copy_compliance_[s.first_copy + c] * rc.transpose() + g0)).inverse();
    }
  }
}

void GroupedSolver::Precondition(const std::vector<Vec3>& r, std::vector<Vec3>* z) const {
  for (size_t c = 0; c < r.size(); ++c) (*z)[c].noalias() = preconditioner_[c] * r[c];
}

int GroupedSolver::SolveInterfaceForces(double tolerance) {
  // Preconditioned conjugate gradients on S lambda = r (lambda_ and residual_ hold the start;
  // copy_move_ gathers G B^T lambda, the copies' move, from the products).
  UpdateInterfacePreconditioner();
  Precondition(residual_, &preconditioned_);
  direction_ = preconditioned_;
  double rz = Dot(residual_, preconditioned_);
  int it = 0;
  while (it < settings_.robust_max_iterations) {
    ++it;
    ApplyInterface(direction_, &q_);
    const double pq = Dot(direction_, q_);
    if (!(pq > 0)) break;
    const double alpha = rz / pq;
    for (size_t c = 0; c < lambda_.size(); ++c) {
      lambda_[c] += alpha * direction_[c];
      residual_[c] -= alpha * q_[c];
      copy_move_[c] += alpha * product_[c];
    }
    if (MaxNorm(residual_) <= tolerance) break;
    Precondition(residual_, &preconditioned_);
    const double rz_next = Dot(residual_, preconditioned_);
    for (size_t c = 0; c < direction_.size(); ++c)
      direction_[c] = preconditioned_[c] + (rz_next / rz) * direction_[c];
    rz = rz_next;
  }
  return it;
}

int GroupedSolver::BindRobust() {
  // Solves S lambda = -g0, S = B G B^T (SPD), from lambda = 0: the warm start is already in
  // the forces the first half of the solve used.
  for (int g = 0; g < num_groups(); ++g) group_rotation_[g] = work_[g].rotation.toRotationMatrix();
  GatherCopyPositions();
  ToGaps(copy_x_, &residual_);
  for (Vec3& r : residual_) r = -r;
  const double tolerance = settings_.gap_tolerance_rel * object_size_m_;
  std::fill(lambda_.begin(), lambda_.end(), Vec3::Zero());
  std::fill(copy_move_.begin(), copy_move_.end(), Vec3::Zero());
  int it = 0;
  if (MaxNorm(residual_) > tolerance) it = SolveInterfaceForces(tolerance);

  // Add the forces B^T lambda to the copies and finish every group's solve with the move they
  // cause, which the CG's products already hold: no substitution with the interface block.
  AddConstraintForces(lambda_);
  for (size_t c = 0; c < copies_.size(); ++c) {
    work_[copies_[c].group].interface_move_m.segment<3>(3 * copies_[c].slot) = copy_move_[c];
    predicted_[c] += lambda_[c];
  }
  pool_->Run(num_groups(), &FinishTask, this);
  return it;
}

void GroupedSolver::AddConstraintForces(const std::vector<Vec3>& lambda) {
  ToCopyForces(lambda, &copy_force_);
  for (size_t c = 0; c < copies_.size(); ++c) {
    NodeOf(work_[copies_[c].group].force, copies_[c].local) += copy_force_[c];
  }
}

bool GroupedSolver::Combine(BodyState* state) {
  // Mass-weighted mean of the copies (the paper's final correction), then v = dx / dt: a node
  // of one group only is its copy, on the workers; a bound node the mean of its copies, whose
  // positions Step gathered into copy_x_ after the bind.
  pool_->Run(num_groups(), &CombineOwnNodesTask, this);
  bool healthy = std::all_of(own_nodes_healthy_.begin(), own_nodes_healthy_.end(),
                             [](uint8_t h) { return h != 0; });
  for (const SharedNode& shared : shared_) {
    Vec3 sum = Vec3::Zero();
    for (int c = shared.first_copy; c < shared.first_copy + shared.count; ++c)
      sum += groups_[copies_[c].group]->mass_kg()[copies_[c].local] * copy_x_[c];
    healthy =
        MoveNode(shared.global, sum / model_->node_mass_kg()[shared.global], state) && healthy;
  }
  return healthy;
}

void GroupedSolver::CombineOwnNodesTask(void* self, int g) {
  auto* s = static_cast<GroupedSolver*>(self);
  bool healthy = true;
  for (const auto& [local, global] : s->own_nodes_[g])
    healthy = s->MoveNode(global, NodeOf(s->work_[g].x, local), s->stepping_) && healthy;
  s->own_nodes_healthy_[g] = healthy;
}

bool GroupedSolver::MoveNode(int node, const Vec3& x, BodyState* state) const {
  const Vec3 v = (x - NodeOf(state->positions_m, node)) / settings_.timestep_s;
  NodeOf(state->velocities_m_per_s, node) = v;
  NodeOf(state->positions_m, node) = x;
  const double max_speed = settings_.max_speed_m_per_s;
  return x.allFinite() && v.squaredNorm() <= max_speed * max_speed;
}

void GroupedSolver::ResetToRest(BodyState* state) {
  state->positions_m = model_->rest_positions_m();
  state->velocities_m_per_s.setZero();
  for (GroupWork& w : work_) {
    w.force.setZero();
    w.rotation = Eigen::Quaterniond::Identity();
  }
  std::fill(predicted_.begin(), predicted_.end(), Vec3::Zero());
  spread_passes_.Reset();
}

void GroupedSolver::MeasureRotationSpread(const Eigen::VectorXd& x) {
  for (int k = 0; k < kSpreadTetsPerStep; ++k) {
    const int e = spread_passes_.next_tet();
    const Mat3 group_rotation = work_[group_of_tet_[e]].rotation.toRotationMatrix();
    spread_passes_.Record(ElementRotationSpread(model_->elements()[e], group_rotation, x));
  }
}

GroupedStepReport GroupedSolver::Step(BodyState* state) noexcept {
  GroupedStepReport report;
  if (settings_.bind_mode == BindMode::kFaithful) {
    for (GroupWork& w : work_) w.force.setZero();  // the paper starts every step from zero
  } else {
    // Warm start, extrapolated: the forces change at about the rate they did last step.
    AddConstraintForces(predicted_);
  }
  stepping_ = state;
  pool_->Run(num_groups(), &PrepareAndSolveTask, this);
  report.bind_iterations =
      settings_.bind_mode == BindMode::kFaithful ? BindFaithful() : BindRobust();
  GatherCopyPositions();
  report.gap_m = MaxGap();
  for (const GroupWork& w : work_)
    report.rotation_iterations_max =
        std::max(report.rotation_iterations_max, w.rotation_iterations);
  if (!Combine(state) || !std::isfinite(report.gap_m)) {
    ResetToRest(state);
    ++resets_;
    report.outcome = GroupedOutcome::kReset;
  } else {
    MeasureRotationSpread(state->positions_m);
  }
  stepping_ = nullptr;
  return report;
}

}  // namespace hapfem
