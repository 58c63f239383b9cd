// ProxyContact: what each probe is told (force, torque, contacts, static stiffness).
#include "solver/proxy_contact.h"

#include <algorithm>
#include <cmath>

#include "solver/dense_cholesky.h"

namespace hapfem {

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

}  // namespace hapfem
