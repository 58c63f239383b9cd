#include "solver/proxy_contact.h"

#include <algorithm>
#include <cmath>

#include "solver/validation.h"

namespace hapfem {
namespace {

// The static compliance is that of K + (1 + T alpha) M / T^2 (GroupSystem with time step T):
// the mass term keeps it finite for a body without fixed nodes and is negligible otherwise.
constexpr double kStaticHorizonS = 100.0;

}  // namespace

void ValidateContactSettings(const ContactSettings& s) {
  RequireValue(s.friction >= 0 && s.friction <= 10, "contact.friction", s.friction, "in [0, 10]");
  RequireValue(s.margin_m > 0 && s.margin_m <= 1, "contact.margin_m", s.margin_m, "in (0, 1]");
  RequireValue(s.gap_tolerance_m > 0 && s.gap_tolerance_m <= 1e-3, "contact.gap_tolerance_m",
               s.gap_tolerance_m, "in (0, 0.001]");
  RequireValue(s.max_contacts >= 1 && s.max_contacts <= 1024, "contact.max_contacts",
               s.max_contacts, "in [1, 1024]");
  RequireValue(s.solver_iterations >= 1 && s.solver_iterations <= 1000, "contact.solver_iterations",
               s.solver_iterations, "in [1, 1000]");
  RequireValue(s.fills_per_step >= 1 && s.fills_per_step <= 1000, "contact.fills_per_step",
               s.fills_per_step, "in [1, 1000]");
  RequireValue(s.cache_nodes >= 1 && s.cache_nodes <= 1000000, "contact.cache_nodes", s.cache_nodes,
               "in [1, 1000000]");
  RequireValue(s.max_probes >= 1 && s.max_probes <= 64, "contact.max_probes", s.max_probes,
               "in [1, 64]");
  RequireValue(s.grasp_release_n > 0 && s.grasp_release_n <= 1000, "contact.grasp_release_n",
               s.grasp_release_n, "in (0, 1000]");
}

ProxyContact::ProxyContact(const FemModel* model, GroupedSolver* solver,
                           const ContactSettings& settings)
    : model_(model), solver_(solver), settings_(settings), dt_(solver->settings().timestep_s) {
  ValidateContactSettings(settings);
  const TetMesh& mesh = model->mesh();
  const int n = model->num_nodes();
  for (int i : SurfaceNodes(mesh))
    if (!model->is_fixed()[i]) surface_nodes_.push_back(i);
  triangles_ = mesh.surface();
  // Deformed edges can be longer than at rest: half as long again.
  for (const Triangle& t : triangles_)
    for (int k = 0; k < 3; ++k)
      search_extra_m_ = std::max(
          search_extra_m_,
          1.5 * (mesh.rest_positions()[t[k]] - mesh.rest_positions()[t[(k + 1) % 3]]).norm());

  // Triangles of each node, and the copies of each free node, as CSR.
  triangle_offsets_.assign(n + 1, 0);
  for (const Triangle& t : triangles_)
    for (int v : t) ++triangle_offsets_[v + 1];
  for (int i = 0; i < n; ++i) triangle_offsets_[i + 1] += triangle_offsets_[i];
  triangle_indices_.resize(triangle_offsets_[n]);
  std::vector<int> fill(triangle_offsets_.begin(), triangle_offsets_.end() - 1);
  for (size_t t = 0; t < triangles_.size(); ++t)
    for (int v : triangles_[t]) triangle_indices_[fill[v]++] = static_cast<int>(t);

  const int groups = solver->num_groups();
  std::vector<std::vector<Copy>> copies_of(n);
  std::vector<int> surface_copies(groups, 0);
  std::vector<uint8_t> on_surface(n, 0);
  for (int i : surface_nodes_) on_surface[i] = 1;
  for (int g = 0; g < groups; ++g) {
    const GroupSystem& group = solver->group(g);
    ratio_.emplace_back(group.num_nodes());
    for (int local = 0; local < group.num_nodes(); ++local) {
      const int node = group.nodes()[local];
      const double share = group.mass_kg()[local] / model->node_mass_kg()[node];
      ratio_[g][local] = share;
      if (model->is_fixed()[node]) continue;
      copies_of[node].push_back({g, local, share});
      surface_copies[g] += on_surface[node];
    }
    caches_.emplace_back(group.num_nodes(), std::clamp(surface_copies[g], 1, settings.cache_nodes));
    scratch_.push_back(group.MakeWork());
  }
  copy_offsets_.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    copy_offsets_[i + 1] = copy_offsets_[i] + static_cast<int>(copies_of[i].size());
    copies_.insert(copies_.end(), copies_of[i].begin(), copies_of[i].end());
  }

  std::vector<int> all_tets(mesh.num_tets());
  for (int t = 0; t < mesh.num_tets(); ++t) all_tets[t] = t;
  static_system_ =
      std::make_unique<GroupSystem>(*model, all_tets, std::vector<int>{}, kStaticHorizonS,
                                    FactorPrecision::kDouble, solver->settings().rotation_fit);
  static_cache_ = std::make_unique<ResponseCache>(
      n, std::clamp(static_cast<int>(surface_nodes_.size()), 1, settings.cache_nodes));
  static_scratch_ = static_system_->MakeWork();
  static_scale_ = kStaticHorizonS * kStaticHorizonS;

  const int m = settings.max_contacts;
  const int max_unique = 6 * m;  // the contacts' nodes and the nodes forced last step
  int max_group_nodes = 0;
  for (int g = 0; g < groups; ++g)
    max_group_nodes = std::max(max_group_nodes, solver->group(g).num_nodes());
  proxies_.assign(settings.max_probes, Proxy());
  contacts_.reserve(m);
  previous_.reserve(m);
  rotations_.assign(groups, Mat3::Identity());
  candidates_.reserve(surface_nodes_.size());
  triangle_mark_.assign(triangles_.size(), -1);
  unique_of_.assign(n, -1);
  unique_.reserve(max_unique);
  unique_slots_.reserve(static_cast<size_t>(max_unique) * groups);
  node_c_.assign(static_cast<size_t>(max_unique) * max_unique, Mat3::Zero());
  w_.assign(static_cast<size_t>(m) * m, Mat3::Zero());
  d_ = Eigen::MatrixXd::Zero(m, m);
  dense_ = Eigen::MatrixXd::Zero(m, m);
  z_ = h_ = rhs_ = Eigen::VectorXd::Zero(m);
  const int stiffness_size = 7 * kStiffnessContacts + 3;
  stiffness_system_ = Eigen::MatrixXd::Zero(stiffness_size, stiffness_size);
  stiffness_rhs_ = Eigen::MatrixXd::Zero(stiffness_size, 3);
  stiffness_pivots_.assign(stiffness_size, 0);
  response_ = Eigen::VectorXf::Zero(3 * max_group_nodes);
  active_.reserve(m);
  in_active_.assign(m, 0);
  held_.assign(static_cast<size_t>(settings.max_probes) * kMaxHeld, Contact{});
  const int held_rows = 3 * std::min(m, settings.max_probes * kMaxHeld);
  held_system_ = Eigen::MatrixXd::Zero(held_rows, held_rows);
  held_rhs_ = Eigen::VectorXd::Zero(held_rows);
  node_force_change_.assign(max_unique, Vec3::Zero());
  previous_force_.assign(max_unique, Vec3::Zero());
  forced_nodes_.reserve(max_unique);
  forces_ = Eigen::VectorXd::Zero(model->num_dofs());
  positions_before_ = model->rest_positions_m();
  solver->set_contact_forces(&forces_);
}

ProxyContact::~ProxyContact() = default;

GroupedStepReport ProxyContact::Step(std::span<const ProbeDrive> probes, BodyState* state,
                                     std::span<ProbeResult> results) {
  positions_before_ = state->positions_m;
  const GroupedStepReport report = solver_->Step(state);
  if (report.outcome == GroupedOutcome::kReset) Reset();
  Solve(probes, state->positions_m, state, results);
  return report;
}

void ProxyContact::Hold(std::span<const ProbeDrive> probes, const BodyState& state,
                        std::span<ProbeResult> results) {
  positions_before_ = state.positions_m;
  Solve(probes, state.positions_m, nullptr, results);
}

void ProxyContact::Reset() {
  for (Proxy& p : proxies_) p = Proxy();
  contacts_.clear();
  previous_.clear();
  for (int node : forced_nodes_) NodeOf(forces_, node).setZero();
  forced_nodes_.clear();
  for (ResponseCache& c : caches_) c.Clear();
  static_cache_->Clear();
}

void ProxyContact::Solve(std::span<const ProbeDrive> probes, const Eigen::VectorXd& positions_m,
                         BodyState* moving, std::span<ProbeResult> results) {
  const bool body_moves = moving != nullptr;
  ++stamp_;
  fills_left_ = settings_.fills_per_step;
  for (int g = 0; g < solver_->num_groups(); ++g)
    rotations_[g] = solver_->group_rotation(g).toRotationMatrix();
  StartProxies(probes, positions_m);
  UpdateGrasps(probes);
  FindContacts(probes, positions_m);
  BeginGrasps(probes, positions_m);
  MatchPreviousForces();
  ResolveNodes(body_moves);
  BuildCompliance(body_moves);
  // The held points and the other contacts, each with the other's forces as they are: once
  // when only one kind is there, in turns when both are.
  bool held = false, free = false;
  for (const Contact& c : contacts_) (c.held ? held : free) = true;
  for (int round = 0; round < (held && free ? kGraspRounds : 1); ++round) {
    if (free && settings_.friction > 0) SolveWithFriction();
    if (free && settings_.friction <= 0) SolveNormal();
    if (held) SolveHeld();
  }
  if (body_moves) ApplyCorrection(moving);
  StoreForces();
  Report(probes, positions_m, results);
  for (const Unique& u : unique_) unique_of_[u.node] = -1;
  std::swap(contacts_, previous_);
}

void ProxyContact::StartProxies(std::span<const ProbeDrive> probes, const Eigen::VectorXd& x) {
  for (size_t p = 0; p < proxies_.size(); ++p) {
    Proxy& q = proxies_[p];
    const bool active = p < probes.size() && probes[p].active &&
                        probes[p].coupling.stiffness_n_per_m > 0 && probes[p].tool.radius_m > 0;
    if (!active) {
      q = Proxy();
      continue;
    }
    const ProbeDrive& d = probes[p];
    if (!q.active) {
      q.waiting = !ToolClear(PlacedTool(d.tool, d.position_m, d.orientation), x);
      if (q.waiting) continue;
      q.active = true;
      q.position = d.position_m;
      q.force_on_body.setZero();
    }
    // The massless proxy between the coupling's spring-damper and the contact forces, implicit
    // in time: k_c (x_d - x) + b_c (v_d - (x - x_prev) / dt) + F = 0, so x = x_target + F / k_eff.
    const double k = d.coupling.stiffness_n_per_m;
    const double b = std::max(0.0, d.coupling.damping_n_s_per_m);
    const double k_eff = k + b / dt_;
    q.compliance = 1.0 / k_eff;
    q.target = (k * d.position_m + b * d.velocity_m_per_s + (b / dt_) * q.position) / k_eff;
    q.start = q.target - q.compliance * q.force_on_body;
  }
}

void ProxyContact::MatchPreviousForces() {
  for (Contact& c : contacts_) {
    c.lambda_prev.setZero();
    for (const Contact& old : previous_) {
      if (old.probe == c.probe && old.key == c.key) {
        c.lambda_prev = old.lambda;
        break;
      }
    }
    c.lambda = c.lambda_prev;
  }
}

int ProxyContact::FillStep(int g, int local) {
  int slot = caches_[g].Find(local, stamp_);
  if (slot >= 0 || fills_left_ <= 0) return slot;
  slot = caches_[g].Insert(local, stamp_);
  if (slot < 0) return slot;
  solver_->group(g).UnitResponse(local, &scratch_[g], caches_[g].Columns(slot));
  ++fills_;
  return slot;
}

int ProxyContact::FillStatic(int node) {
  int slot = static_cache_->Find(node, stamp_);
  if (slot >= 0 || fills_left_ <= 0) return slot;
  slot = static_cache_->Insert(node, stamp_);
  if (slot < 0) return slot;
  static_system_->UnitResponse(node, &static_scratch_, static_cache_->Columns(slot));
  ++fills_;
  return slot;
}

int ProxyContact::AddUnique(int node, bool body_moves) {
  if (unique_of_[node] >= 0) return unique_of_[node];
  unique_of_[node] = static_cast<int>(unique_.size());
  Unique u{node, model_->is_fixed()[node] != 0, true, static_cast<int>(unique_slots_.size()), -1};
  const int64_t fills_before = fills_;
  if (!u.fixed) {
    for (int k = copy_offsets_[node]; k < copy_offsets_[node + 1]; ++k) {
      const int slot = body_moves ? FillStep(copies_[k].group, copies_[k].local) : -1;
      if (slot < 0) u.resolved = false;
      unique_slots_.push_back(slot);
    }
    u.static_slot = FillStatic(node);
  }
  // One fill of the budget per node, whatever it computed.
  if (fills_ != fills_before) --fills_left_;
  previous_force_[unique_.size()] = NodeOf(forces_, node);
  unique_.push_back(u);
  return unique_of_[node];
}

void ProxyContact::ResolveNodes(bool body_moves) {
  unique_.clear();
  unique_slots_.clear();
  for (Contact& c : contacts_)
    for (int i = 0; i < c.count; ++i) c.unique[i] = AddUnique(c.node[i], body_moves);
  // The nodes the last step's forces acted on: this step removes them where no contact holds
  // them any more (the contacts change from tick to tick: a node's force may pass to an edge).
  for (int node : forced_nodes_) AddUnique(node, body_moves);
}

Mat3 ProxyContact::StepResponse(int ua, int ub) const {
  const Unique& a = unique_[ua];
  const Unique& b = unique_[ub];
  if (a.fixed || b.fixed) return Mat3::Zero();
  if (!a.resolved || !b.resolved) {
    // Lumped-mass fallback until the node's columns are cached: A_j ~ (1 + dt alpha) M_j.
    if (ua != ub) return Mat3::Zero();
    const double c = 1.0 + dt_ * model_->damping().alpha_per_s;
    return (dt_ * dt_ / (c * model_->node_mass_kg()[b.node])) * Mat3::Identity();
  }
  Mat3 sum = Mat3::Zero();
  for (int kb = copy_offsets_[b.node]; kb < copy_offsets_[b.node + 1]; ++kb) {
    const Copy& cb = copies_[kb];
    for (int ka = copy_offsets_[a.node]; ka < copy_offsets_[a.node + 1]; ++ka) {
      const Copy& ca = copies_[ka];
      if (ca.group != cb.group) continue;
      const int slot = unique_slots_[b.first_slot + (kb - copy_offsets_[b.node])];
      const Mat3 y = caches_[cb.group].Columns(slot).block<3, 3>(3 * ca.local, 0).cast<double>();
      const Mat3& r = rotations_[cb.group];
      sum.noalias() += (ca.share * cb.share) * (r * y * r.transpose());
    }
  }
  return dt_ * dt_ * sum;
}

Mat3 ProxyContact::StaticResponse(int ua, int ub) const {
  const Unique& a = unique_[ua];
  const Unique& b = unique_[ub];
  if (a.fixed || b.fixed) return Mat3::Zero();
  const Mat3 y = static_cache_->Columns(b.static_slot).block<3, 3>(3 * a.node, 0).cast<double>();
  // Corotated with the group of the force's node.
  const Mat3& r = rotations_[copies_[copy_offsets_[b.node]].group];
  return static_scale_ * (r * y * r.transpose());
}

Mat3 ProxyContact::StaticBlock(const Contact& ci, const Contact& cj) const {
  Mat3 s = Mat3::Zero();
  for (int i = 0; i < ci.count; ++i)
    for (int j = 0; j < cj.count; ++j)
      s.noalias() += (ci.weight[i] * cj.weight[j]) * StaticResponse(ci.unique[i], cj.unique[j]);
  return s;
}

void ProxyContact::BuildCompliance(bool body_moves) {
  const int u = static_cast<int>(unique_.size());
  const int m = static_cast<int>(contacts_.size());
  for (int a = 0; a < u; ++a)
    for (int b = 0; b < u; ++b)
      node_c_[static_cast<size_t>(a) * u + b] = body_moves ? StepResponse(a, b) : Mat3::Zero();
  for (int k = 0; k < m; ++k) {
    const Contact& ck = contacts_[k];
    for (int l = 0; l < m; ++l) {
      const Contact& cl = contacts_[l];
      Mat3 w = Mat3::Zero();
      for (int i = 0; i < ck.count; ++i)
        for (int j = 0; j < cl.count; ++j)
          w.noalias() += (ck.weight[i] * cl.weight[j]) *
                         node_c_[static_cast<size_t>(ck.unique[i]) * u + cl.unique[j]];
      // The proxy moves by its compliance under every contact force of its probe.
      if (ck.probe == cl.probe) w.diagonal().array() += proxies_[ck.probe].compliance;
      w_[static_cast<size_t>(k) * m + l] = w;
      d_(k, l) = ck.normal.dot(w * cl.normal);
    }
  }
  // What removing last step's forces would do to each contact's point relative to its proxy:
  // the body gives back C f_prev, the proxy goes back to its target.
  for (Contact& c : contacts_) {
    c.unloaded = -proxies_[c.probe].compliance * proxies_[c.probe].force_on_body;
    for (int i = 0; i < c.count; ++i)
      for (int b = 0; b < u; ++b)
        if (!previous_force_[b].isZero(0.0))
          c.unloaded.noalias() -= c.weight[i] * (node_c_[static_cast<size_t>(c.unique[i]) * u + b] *
                                                 previous_force_[b]);
  }
}

void ProxyContact::ApplyCorrection(BodyState* state) {
  const int u = static_cast<int>(unique_.size());
  for (int i = 0; i < u; ++i) node_force_change_[i] = -previous_force_[i];
  for (const Contact& c : contacts_)
    for (int i = 0; i < c.count; ++i) node_force_change_[c.unique[i]] += c.weight[i] * c.lambda;
  const double inv_dt = 1.0 / dt_;
  const auto move = [&](int node, const Vec3& dx) {
    NodeOf(state->positions_m, node) += dx;
    NodeOf(state->velocities_m_per_s, node) += inv_dt * dx;
  };
  for (int i = 0; i < u; ++i) {
    const Unique& b = unique_[i];
    const Vec3& f = node_force_change_[i];
    if (b.fixed || f.isZero(0.0)) continue;
    if (!b.resolved) {
      move(b.node, StepResponse(i, i) * f);
      continue;
    }
    // dx of every copy of the group = dt^2 R_j (A_j^-1 columns) R_j^T (share f), averaged
    // into the nodes by mass like GroupedSolver::Combine.
    for (int k = copy_offsets_[b.node]; k < copy_offsets_[b.node + 1]; ++k) {
      const Copy& cb = copies_[k];
      const Mat3& r = rotations_[cb.group];
      const Eigen::Vector3f v = (dt_ * dt_ * cb.share * (r.transpose() * f)).cast<float>();
      const int slot = unique_slots_[b.first_slot + (k - copy_offsets_[b.node])];
      const GroupSystem& group = solver_->group(cb.group);
      auto response = response_.head(3 * group.num_nodes());
      response.noalias() = caches_[cb.group].Columns(slot) * v;
      for (int local = 0; local < group.num_nodes(); ++local) {
        const Eigen::Vector3f y = response.segment<3>(3 * local);
        if (y.isZero(0.0f)) continue;
        move(group.nodes()[local], ratio_[cb.group][local] * (r * y.cast<double>()));
      }
    }
  }
}

void ProxyContact::StoreForces() {
  for (int node : forced_nodes_) NodeOf(forces_, node).setZero();
  forced_nodes_.clear();
  for (Proxy& q : proxies_) q.force_on_body.setZero();
  for (const Contact& c : contacts_) {
    proxies_[c.probe].force_on_body += c.lambda;
    for (int i = 0; i < c.count; ++i) {
      if (unique_[c.unique[i]].fixed || c.lambda.isZero(0.0)) continue;
      if (NodeOf(forces_, c.node[i]).isZero(0.0)) forced_nodes_.push_back(c.node[i]);
      NodeOf(forces_, c.node[i]) += c.weight[i] * c.lambda;
    }
  }
}

}  // namespace hapfem
