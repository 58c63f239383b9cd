#include "solver/proxy_contact.h"

#include <algorithm>
#include <cmath>

#include "solver/validation.h"

namespace hapfem {
namespace {

// The static compliance is that of K + (1 + T alpha) M / T^2 (GroupSystem with time step T):
// the mass term keeps it finite for a body without fixed nodes and is negligible otherwise.
constexpr double kStaticHorizonS = 100.0;
// A triangle's closest point nearer than this (in barycentric weight) to an edge belongs to
// the edge's contact, and one near two edges (a corner) to the node's.
constexpr double kInteriorWeight = 0.02;
// Tool-to-point distances below this have no direction of their own, m.
constexpr double kTinyDistanceM = 1e-12;

// Cholesky of the leading n x n block of `a` in place (L in the lower triangle). False when
// the block is not positive definite.
bool CholeskyInPlace(Eigen::MatrixXd* a, int n) {
  Eigen::MatrixXd& m = *a;
  for (int j = 0; j < n; ++j) {
    double d = m(j, j);
    for (int k = 0; k < j; ++k) d -= m(j, k) * m(j, k);
    if (!(d > 0)) return false;
    d = std::sqrt(d);
    m(j, j) = d;
    for (int i = j + 1; i < n; ++i) {
      double s = m(i, j);
      for (int k = 0; k < j; ++k) s -= m(i, k) * m(j, k);
      m(i, j) = s / d;
    }
  }
  return true;
}

// b = (L L^T)^-1 b with L from CholeskyInPlace.
void CholeskySolveInPlace(const Eigen::MatrixXd& l, int n, double* b) {
  for (int i = 0; i < n; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l(i, k) * b[k];
    b[i] = s / l(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (int k = i + 1; k < n; ++k) s -= l(k, i) * b[k];
    b[i] = s / l(i, i);
  }
}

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
  static_system_ = std::make_unique<GroupSystem>(*model, all_tets, std::vector<int>{},
                                                 kStaticHorizonS, FactorPrecision::kDouble);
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
  solution_ = Eigen::MatrixXd::Zero(m, 3);
  response_ = Eigen::VectorXf::Zero(3 * max_group_nodes);
  active_.reserve(m);
  in_active_.assign(m, 0);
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
  Solve(probes, state, true, results);
  return report;
}

void ProxyContact::Hold(std::span<const ProbeDrive> probes, const BodyState& state,
                        std::span<ProbeResult> results) {
  positions_before_ = state.positions_m;
  Solve(probes, const_cast<BodyState*>(&state), false, results);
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

void ProxyContact::Solve(std::span<const ProbeDrive> probes, BodyState* state, bool body_moves,
                         std::span<ProbeResult> results) {
  ++stamp_;
  fills_left_ = settings_.fills_per_step;
  for (int g = 0; g < solver_->num_groups(); ++g)
    rotations_[g] = solver_->group_rotation(g).toRotationMatrix();
  StartProxies(probes);
  FindContacts(probes, state->positions_m);
  MatchPreviousForces();
  ResolveNodes(body_moves);
  BuildCompliance(body_moves);
  if (settings_.friction > 0) {
    SolveWithFriction();
  } else {
    SolveNormal();
  }
  if (body_moves) ApplyCorrection(state);
  StoreForces();
  Report(probes, state->positions_m, results);
  for (const Unique& u : unique_) unique_of_[u.node] = -1;
  std::swap(contacts_, previous_);
}

void ProxyContact::StartProxies(std::span<const ProbeDrive> probes) {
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

void ProxyContact::FindContacts(std::span<const ProbeDrive> probes, const Eigen::VectorXd& x) {
  contacts_.clear();
  for (size_t p = 0; p < probes.size() && p < proxies_.size(); ++p) {
    const Proxy& q = proxies_[p];
    if (!q.active) continue;
    const PlacedTool tool(probes[p].tool, q.start, probes[p].orientation);
    const double reach = tool.radius_m + settings_.margin_m;
    const int64_t mark = stamp_ * 64 + static_cast<int64_t>(p);
    // Triangles are searched around the nodes within an edge length of the reach: a tool
    // between nodes touches their triangles while every node is beyond the margin.
    const double search = reach + search_extra_m_;
    candidates_.clear();
    for (int node : surface_nodes_) {
      const Vec3 xi = NodeOf(x, node);
      const Vec3 axis = tool.ClosestAxisPoint(xi);
      const double d2 = (xi - axis).squaredNorm();
      if (d2 >= search * search) continue;
      candidates_.push_back(node);
      if (d2 >= reach * reach) continue;
      const double distance = std::sqrt(d2);
      Contact c{};
      c.probe = static_cast<int>(p);
      c.key = node;
      c.count = 1;
      c.node[0] = node;
      c.weight[0] = 1.0;
      c.normal = distance > kTinyDistanceM ? Vec3((xi - axis) / distance) : VertexNormal(node, x);
      c.axis_point = axis;
      c.gap = distance - tool.radius_m;
      AddContact(c);
    }
    // The interior of the triangles around the candidates (a small tool between nodes).
    for (int node : candidates_) {
      for (int k = triangle_offsets_[node]; k < triangle_offsets_[node + 1]; ++k) {
        const int t = triangle_indices_[k];
        if (triangle_mark_[t] == mark) continue;
        triangle_mark_[t] = mark;
        const Triangle& tri = triangles_[t];
        const Vec3 a = NodeOf(x, tri[0]), b = NodeOf(x, tri[1]), cpos = NodeOf(x, tri[2]);
        double w[3];
        // Alternating projections between the axis segment and the triangle (one suffices
        // for a sphere).
        Vec3 axis = tool.ClosestAxisPoint((a + b + cpos) / 3.0);
        Vec3 point = ClosestPointOnTriangle(axis, a, b, cpos, w);
        axis = tool.ClosestAxisPoint(point);
        point = ClosestPointOnTriangle(axis, a, b, cpos, w);
        // A point inside the triangle is the triangle's contact; on an edge, the edge's (one
        // for both of its triangles); at a corner, the node's (above).
        int inside = 0;
        for (double wi : w) inside += wi >= kInteriorWeight;
        if (inside < 2) continue;
        const double distance = (point - axis).norm();
        if (distance >= reach) continue;
        Contact c{};
        c.probe = static_cast<int>(p);
        if (inside == 3) {
          c.key = -(static_cast<int64_t>(t) + 1);
          for (int i = 0; i < 3; ++i) {
            c.node[c.count] = tri[i];
            c.weight[c.count++] = w[i];
          }
        } else {
          double sum = 0.0;
          for (int i = 0; i < 3; ++i) {
            if (w[i] < kInteriorWeight) continue;
            c.node[c.count] = tri[i];
            c.weight[c.count++] = w[i];
            sum += w[i];
          }
          for (int i = 0; i < 2; ++i) c.weight[i] /= sum;
          c.edge = (NodeOf(x, c.node[1]) - NodeOf(x, c.node[0])).normalized();
          const int64_t lo = std::min(c.node[0], c.node[1]), hi = std::max(c.node[0], c.node[1]);
          c.key = -(static_cast<int64_t>(triangles_.size()) + 1 + lo * model_->num_nodes() + hi);
          if (HasContact(c.probe, c.key)) continue;
        }
        c.normal = distance > kTinyDistanceM ? Vec3((point - axis) / distance)
                                             : Vec3((b - a).cross(cpos - a).normalized());
        c.axis_point = axis;
        c.gap = distance - tool.radius_m;
        AddContact(c);
      }
    }
  }
  // Deepest first: they get the cache's fills first.
  std::sort(contacts_.begin(), contacts_.end(),
            [](const Contact& a, const Contact& b) { return a.gap < b.gap; });
  // For friction: the tangential motion of each contact relative to its proxy in this step.
  for (Contact& c : contacts_) {
    Vec3 moved = proxies_[c.probe].position - proxies_[c.probe].start;
    for (int i = 0; i < c.count; ++i)
      moved += c.weight[i] * (NodeOf(x, c.node[i]) - NodeOf(positions_before_, c.node[i]));
    c.slip = moved - c.normal.dot(moved) * c.normal;
  }
}

bool ProxyContact::HasContact(int probe, int64_t key) const {
  for (const Contact& c : contacts_)
    if (c.probe == probe && c.key == key) return true;
  return false;
}

void ProxyContact::AddContact(const Contact& contact) {
  if (static_cast<int>(contacts_.size()) < settings_.max_contacts) {
    contacts_.push_back(contact);
    return;
  }
  // Full: the new one replaces the shallowest if it is deeper.
  auto shallowest =
      std::max_element(contacts_.begin(), contacts_.end(),
                       [](const Contact& a, const Contact& b) { return a.gap < b.gap; });
  if (contact.gap < shallowest->gap) *shallowest = contact;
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

void ProxyContact::SolveNormal() {
  // Frictionless: lambda_k = z_k n_k. The gaps are affine in z, g = h + D z, with h the gaps
  // with no contact force at all (the step applied last step's; Unloaded removes them).
  const int m = static_cast<int>(contacts_.size());
  if (m == 0) return;
  for (int k = 0; k < m; ++k) {
    h_[k] = contacts_[k].gap + contacts_[k].normal.dot(contacts_[k].unloaded);
    z_[k] = std::max(0.0, contacts_[k].normal.dot(contacts_[k].lambda_prev));
  }
  const double tol = settings_.gap_tolerance_m;
  const auto gap_of = [&](int k) { return h_[k] + d_.row(k).head(m).dot(z_.head(m)); };

  // Active set: solve D_AA z_A = -h_A with the rest at zero; drop negative forces, add open
  // violated gaps; a few rounds.
  for (int k = 0; k < m; ++k) in_active_[k] = z_[k] > 0 || gap_of(k) < 0;
  for (int round = 0; round < 2 * m + 2; ++round) {
    active_.clear();
    for (int k = 0; k < m; ++k)
      if (in_active_[k]) active_.push_back(k);
    const int a = static_cast<int>(active_.size());
    // Contacts on the same nodes (a node and an edge next to it) make D nearly singular; a
    // compliance of 1e-9 of the mean diagonal keeps the forces bounded and moves the gaps by
    // far less than the tolerance.
    double trace = 0.0;
    for (int i = 0; i < a; ++i) trace += d_(active_[i], active_[i]);
    for (int i = 0; i < a; ++i) {
      rhs_[i] = -h_[active_[i]];
      for (int j = 0; j < a; ++j) dense_(i, j) = d_(active_[i], active_[j]);
      dense_(i, i) += 1e-9 * trace / a;
    }
    if (!CholeskyInPlace(&dense_, a)) break;  // degenerate: Gauss-Seidel alone below
    CholeskySolveInPlace(dense_, a, rhs_.data());
    z_.head(m).setZero();
    bool changed = false;
    for (int i = 0; i < a; ++i) {
      if (rhs_[i] < 0) {
        in_active_[active_[i]] = 0;
        changed = true;
      } else {
        z_[active_[i]] = rhs_[i];
      }
    }
    if (changed) {
      for (int i = 0; i < a; ++i) z_[active_[i]] = std::max(0.0, rhs_[i]);
      continue;
    }
    for (int k = 0; k < m; ++k) {
      if (!in_active_[k] && gap_of(k) < -tol) {
        in_active_[k] = 1;
        changed = true;
      }
    }
    if (!changed) break;
  }
  // Projected Gauss-Seidel: exact when the active set was, and a safe answer when it was not.
  for (int sweep = 0; sweep < settings_.solver_iterations; ++sweep) {
    double worst = 0.0;
    for (int k = 0; k < m; ++k) {
      const double g = gap_of(k);
      const double next = std::max(0.0, z_[k] - g / d_(k, k));
      worst = std::max(worst, std::abs(next - z_[k]) * d_(k, k));
      z_[k] = next;
    }
    if (worst <= tol) break;
  }
  for (int k = 0; k < m; ++k) {
    contacts_[k].lambda = z_[k] * contacts_[k].normal;
    contacts_[k].gap = gap_of(k);
  }
}

void ProxyContact::SolveWithFriction() {
  // Projected Gauss-Seidel on the 3D forces: normal, then tangential within the Coulomb cone
  // |lambda_t| <= mu lambda_n, the tangential target being no slip in this step.
  const int m = static_cast<int>(contacts_.size());
  const double mu = settings_.friction;
  const auto moved = [&](int k) {  // displacement of contact k relative to its proxy, so far
    Vec3 u = contacts_[k].unloaded;
    for (int l = 0; l < m; ++l)
      u.noalias() += w_[static_cast<size_t>(k) * m + l] * contacts_[l].lambda;
    return u;
  };
  for (Contact& c : contacts_) {
    const double ln = std::max(0.0, c.normal.dot(c.lambda));
    Vec3 lt = c.lambda - c.normal.dot(c.lambda) * c.normal;
    if (lt.norm() > mu * ln) lt *= mu * ln / lt.norm();
    c.lambda = ln * c.normal + lt;
  }
  for (int sweep = 0; sweep < settings_.solver_iterations; ++sweep) {
    double worst = 0.0;
    for (int k = 0; k < m; ++k) {
      Contact& c = contacts_[k];
      const Mat3& wkk = w_[static_cast<size_t>(k) * m + k];
      Vec3 u = moved(k);
      const double ln = c.normal.dot(c.lambda);
      const double ln_next = std::max(0.0, ln - (c.gap + c.normal.dot(u)) / d_(k, k));
      const Vec3 before = c.lambda;
      c.lambda += (ln_next - ln) * c.normal;
      u.noalias() += wkk * (c.lambda - before);
      const Vec3 slip = c.slip + u - c.normal.dot(c.slip + u) * c.normal;
      const double wt = std::max((wkk.trace() - d_(k, k)) / 2.0, 1e-12);
      Vec3 lt = c.lambda - ln_next * c.normal - slip / wt;
      if (lt.norm() > mu * ln_next) lt *= (lt.norm() > 0 ? mu * ln_next / lt.norm() : 0.0);
      c.lambda = ln_next * c.normal + lt;
      worst = std::max(worst, (c.lambda - before).norm() * d_(k, k));
    }
    if (worst <= settings_.gap_tolerance_m) break;
  }
  for (int k = 0; k < m; ++k) contacts_[k].gap += contacts_[k].normal.dot(moved(k));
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

void ProxyContact::Report(std::span<const ProbeDrive> probes, const Eigen::VectorXd& x,
                          std::span<ProbeResult> results) {
  const int m = static_cast<int>(contacts_.size());
  for (size_t p = 0; p < results.size(); ++p) {
    ProbeResult& r = results[p];
    r = ProbeResult();
    if (p >= proxies_.size() || !proxies_[p].active) continue;
    Proxy& q = proxies_[p];
    const ProbeDrive& drive = probes[p];
    r.force_n = -q.force_on_body;
    const Vec3 position = q.target + q.compliance * r.force_n;
    r.proxy_position_m = position;
    r.proxy_orientation = drive.orientation;
    r.proxy_velocity_m_per_s = (position - q.position) / dt_;
    q.position = position;

    // Torque about the reference point, the strongest contacts, and the pushing ones for the
    // stiffness (those with static columns).
    active_.clear();
    int reported_contact[ProbeResult::kMaxReported];
    for (int k = 0; k < m; ++k) {
      const Contact& c = contacts_[k];
      if (c.probe != static_cast<int>(p)) continue;
      const Vec3 on_tool = c.axis_point + drive.tool.radius_m * c.normal;
      r.torque_n_m += (on_tool - q.start).cross(-c.lambda);
      const double normal_force = c.normal.dot(c.lambda);
      if (!(normal_force > 0)) continue;
      ++r.contact_count;
      bool has_static = true;
      for (int i = 0; i < c.count; ++i) {
        const Unique& un = unique_[c.unique[i]];
        has_static = has_static && (un.fixed || un.static_slot >= 0);
      }
      if (has_static) active_.push_back(k);
      ContactReport report;
      for (int i = 0; i < c.count; ++i) report.point_m += c.weight[i] * NodeOf(x, c.node[i]);
      report.normal = -c.normal;
      report.gap_m = c.gap;
      report.force_n = normal_force;
      int at = r.reported;
      while (at > 0 && r.contacts[at - 1].force_n < normal_force) --at;
      if (at >= ProbeResult::kMaxReported) continue;
      for (int j = std::min(r.reported, ProbeResult::kMaxReported - 1); j > at; --j) {
        r.contacts[j] = r.contacts[j - 1];
        reported_contact[j] = reported_contact[j - 1];
      }
      r.contacts[at] = report;
      reported_contact[at] = has_static ? k : -1;
      r.reported = std::min(r.reported + 1, ProbeResult::kMaxReported);
    }
    for (int j = 0; j < r.reported; ++j) {
      const int k = reported_contact[j];
      if (k >= 0) r.contacts[j].compliance_m_per_n = StaticBlock(contacts_[k], contacts_[k]);
    }

    r.stiffness_n_per_m = StaticStiffness(drive.coupling.stiffness_n_per_m, drive.tool.radius_m);
  }
}

Mat3 ProxyContact::StaticStiffness(double coupling_n_per_m, double radius_m) {
  // Linearised statics of the pushing contacts A (active_) at a fixed active set, for a move
  // dc of the proxy: the gaps stay closed, n_k . (dx_k - dc) = 0 with dx_k = sum_l S_kl df_l,
  // and the normals turn with the relative motion, dn_k = P_k (dx_k - dc) / d_k
  // (P = I - n n^T, d the distance from the axis). To first order:
  //   dlambda = Q dc,   Q = (N^T S N)^-1 N^T
  //   dF = H dc,        H = -N Q + G - T Q,   G = sum_k lambda_k P_k / d_k  (P_k: the
  //                     directions the normal turns in: all tangents at a node, the one
  //                     across an edge, none inside a triangle),
  //                     T Q = sum_k (lambda_k / d_k) P_k sum_l S_kl n_l Q_l
  // and the coupling closes it: k_c (dx_d - dc) + dF = 0, so K = dF/dx_d = k_c H (k_c - H)^-1.
  const int a = static_cast<int>(active_.size());
  if (a == 0) return Mat3::Zero();
  for (int i = 0; i < a; ++i) {
    const Contact& ci = contacts_[active_[i]];
    for (int j = 0; j < a; ++j) {
      w_[static_cast<size_t>(i) * a + j] = StaticBlock(ci, contacts_[active_[j]]);
    }
  }
  // N^T S N, symmetrised (each column is corotated with its own node's group).
  double trace = 0.0;
  for (int i = 0; i < a; ++i) {
    for (int j = 0; j <= i; ++j) {
      const double sij = contacts_[active_[i]].normal.dot(w_[static_cast<size_t>(i) * a + j] *
                                                          contacts_[active_[j]].normal);
      const double sji = contacts_[active_[j]].normal.dot(w_[static_cast<size_t>(j) * a + i] *
                                                          contacts_[active_[i]].normal);
      dense_(i, j) = dense_(j, i) = 0.5 * (sij + sji);
    }
    trace += dense_(i, i);
  }
  // Close contacts make N^T S N nearly singular; a relative 1e-9 keeps Q finite.
  for (int i = 0; i < a; ++i) dense_(i, i) += 1e-9 * trace / a;
  if (!CholeskyInPlace(&dense_, a)) return Mat3::Zero();
  for (int d = 0; d < 3; ++d) {
    for (int i = 0; i < a; ++i) rhs_[i] = contacts_[active_[i]].normal[d];
    CholeskySolveInPlace(dense_, a, rhs_.data());
    solution_.col(d).head(a) = rhs_.head(a);
  }
  Mat3 h = Mat3::Zero();
  for (int k = 0; k < a; ++k) {
    const Contact& ck = contacts_[active_[k]];
    h.noalias() -= ck.normal * solution_.row(k).head<3>();
    // The normal turns in the directions the contact point cannot slide along: every
    // tangent at a node, the one across an edge, none on a triangle's interior.
    Mat3 turning = Mat3::Zero();
    if (ck.count == 1) turning = Mat3::Identity() - ck.normal * ck.normal.transpose();
    if (ck.count == 2) {
      turning =
          Mat3::Identity() - ck.normal * ck.normal.transpose() - ck.edge * ck.edge.transpose();
    }
    const double lambda = ck.normal.dot(ck.lambda);
    const double distance = radius_m + std::max(ck.gap, 0.0);
    const Mat3 turn = (lambda / distance) * turning;
    h += turn;
    Mat3 moved = Mat3::Zero();  // sum_l S_kl n_l Q_l
    for (int l = 0; l < a; ++l)
      moved.noalias() += (w_[static_cast<size_t>(k) * a + l] * contacts_[active_[l]].normal) *
                         solution_.row(l).head<3>();
    h.noalias() -= turn * moved;
  }
  const Mat3 closing = coupling_n_per_m * Mat3::Identity() - h;
  if (!(std::abs(closing.determinant()) > 1e-12 * std::pow(coupling_n_per_m, 3))) return h;
  return coupling_n_per_m * h * closing.inverse();
}

Vec3 ProxyContact::VertexNormal(int node, const Eigen::VectorXd& x) const {
  Vec3 sum = Vec3::Zero();
  for (int k = triangle_offsets_[node]; k < triangle_offsets_[node + 1]; ++k) {
    const Triangle& t = triangles_[triangle_indices_[k]];
    const Vec3 a = NodeOf(x, t[0]);
    sum += (NodeOf(x, t[1]) - a).cross(NodeOf(x, t[2]) - a);
  }
  return sum.norm() > 0 ? Vec3(sum.normalized()) : Vec3::UnitZ();
}

}  // namespace hapfem
