// ProxyContact: grasping — the held points' bilateral constraints, their forces and stiffness.
#include <algorithm>
#include <cmath>

#include "solver/dense_solve.h"
#include "solver/proxy_contact.h"

namespace hapfem {

void ProxyContact::UpdateGrasps(std::span<const ProbeDrive> probes) {
  for (size_t p = 0; p < proxies_.size(); ++p) {
    Proxy& q = proxies_[p];
    const bool grasp = q.active && p < probes.size() && probes[p].grasp;
    if (!grasp) {
      q.held_count = 0;
      q.released = false;  // let up: the next press grasps again
    }
  }
}

void ProxyContact::AddHeldContacts(int probe, const ProbeDrive& drive, const Eigen::VectorXd& x) {
  const Proxy& q = proxies_[probe];
  const PlacedTool tool(drive.tool, q.start, drive.orientation);
  for (int i = 0; i < q.held_count; ++i) {
    Contact c = held_[static_cast<size_t>(probe) * kMaxHeld + i];
    Vec3 point = Vec3::Zero();
    for (int j = 0; j < c.count; ++j) point += c.weight[j] * NodeOf(x, c.node[j]);
    c.axis_point = tool.ClosestAxisPoint(point);
    const double distance = (point - c.axis_point).norm();
    if (distance > kTinyDistanceM) c.normal = (point - c.axis_point) / distance;
    c.gap = distance - tool.radius_m;
    c.slip.setZero();
    // What the constraint closes: the point's place relative to the proxy, less where it is held.
    c.hold_error = point - q.start - c.offset;
    if (static_cast<int>(contacts_.size()) < settings_.max_contacts) contacts_.push_back(c);
  }
}

void ProxyContact::BeginGrasps(std::span<const ProbeDrive> probes, const Eigen::VectorXd& x) {
  for (size_t p = 0; p < proxies_.size() && p < probes.size(); ++p) {
    Proxy& q = proxies_[p];
    if (!q.active || !probes[p].grasp || q.held_count > 0 || q.released) continue;
    // The surface points under the tool: its contacts within the margin (nodes, edges' and
    // faces' points), deepest first as FindContacts sorted them.
    for (Contact& c : contacts_) {
      if (c.probe != static_cast<int>(p) || q.held_count >= kMaxHeld) continue;
      Vec3 point = Vec3::Zero();
      for (int j = 0; j < c.count; ++j) point += c.weight[j] * NodeOf(x, c.node[j]);
      c.held = true;
      c.offset = point - q.start;
      c.hold_error.setZero();
      held_[p * kMaxHeld + q.held_count++] = c;
    }
    if (q.held_count == 0) continue;
    // The rest of the probe's contacts give way to the held points.
    contacts_.erase(
        std::remove_if(contacts_.begin(), contacts_.end(),
                       [&](const Contact& c) { return c.probe == static_cast<int>(p) && !c.held; }),
        contacts_.end());
  }
}

void ProxyContact::SolveHeld() {
  // W_HH lambda_H = -(hold error + unloaded + W_HO lambda_O): every held point where its proxy
  // holds it, the other contacts' forces as they are.
  const int m = static_cast<int>(contacts_.size());
  active_.clear();
  for (int k = 0; k < m; ++k)
    if (contacts_[k].held) active_.push_back(k);
  const int n = static_cast<int>(active_.size());
  if (n == 0) return;
  double trace = 0.0;
  for (int i = 0; i < n; ++i) trace += w_[static_cast<size_t>(active_[i]) * m + active_[i]].trace();
  for (int i = 0; i < n; ++i) {
    const int k = active_[i];
    Vec3 rhs = -(contacts_[k].hold_error + contacts_[k].unloaded);
    for (int l = 0; l < m; ++l)
      if (!contacts_[l].held)
        rhs.noalias() -= w_[static_cast<size_t>(k) * m + l] * contacts_[l].lambda;
    held_rhs_.segment<3>(3 * i) = rhs;
    for (int j = 0; j < n; ++j)
      held_system_.block<3, 3>(3 * i, 3 * j) = w_[static_cast<size_t>(k) * m + active_[j]];
  }
  // Held points on the same nodes make W nearly singular; as in SolveNormal, 1e-9 of the mean
  // diagonal keeps the forces bounded and the points within far less than the gap tolerance.
  for (int i = 0; i < 3 * n; ++i) held_system_(i, i) += 1e-9 * trace / (3 * n);
  if (!CholeskyInPlace(&held_system_, 3 * n)) return;
  CholeskySolveInPlace(held_system_, 3 * n, held_rhs_.data());
  for (int i = 0; i < n; ++i) contacts_[active_[i]].lambda = held_rhs_.segment<3>(3 * i);
}

Mat3 ProxyContact::GraspStiffness(int probe, double coupling_n_per_m) {
  // The held patch moves with the proxy by dc: S df = E dc (E stacks identities), so the
  // patch's stiffness is K_b = E^T S^-1 E; the massless proxy on its coupling,
  // K_b dc = k_c (dx - dc), gives the device dF = -k_c (dx - dc) = -k_c (K_b + k_c)^-1 K_b dx.
  active_.clear();
  for (int k = 0; k < static_cast<int>(contacts_.size()); ++k) {
    const Contact& c = contacts_[k];
    if (c.probe != probe || !c.held) continue;
    bool has_static = true;
    for (int i = 0; i < c.count; ++i) {
      const Unique& u = unique_[c.unique[i]];
      has_static = has_static && (u.fixed || u.static_slot >= 0);
    }
    if (has_static) active_.push_back(k);
  }
  const int n = static_cast<int>(active_.size());
  if (n == 0) return Mat3::Zero();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      held_system_.block<3, 3>(3 * i, 3 * j) =
          StaticBlock(contacts_[active_[i]], contacts_[active_[j]]);
  double trace = 0.0;
  for (int i = 0; i < 3 * n; ++i) trace += held_system_(i, i);
  for (int i = 0; i < 3 * n; ++i) held_system_(i, i) += 1e-9 * trace / (3 * n);
  if (!CholeskyInPlace(&held_system_, 3 * n)) return Mat3::Zero();
  Mat3 patch = Mat3::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    held_rhs_.head(3 * n).setZero();
    for (int i = 0; i < n; ++i) held_rhs_[3 * i + axis] = 1.0;
    CholeskySolveInPlace(held_system_, 3 * n, held_rhs_.data());
    for (int i = 0; i < n; ++i) patch.col(axis) += held_rhs_.segment<3>(3 * i);
  }
  const Mat3 k_c = coupling_n_per_m * Mat3::Identity();
  return -coupling_n_per_m * (patch + k_c).inverse() * patch;
}

}  // namespace hapfem
