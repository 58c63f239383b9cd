// ProxyContact: what each probe is told (force, torque, contacts, static stiffness).
#include "solver/proxy_contact.h"

#include <algorithm>
#include <cmath>

#include "solver/dense_solve.h"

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

Mat3 ProxyContact::NodeToContact(int u, const Contact& c) const {
  Mat3 s = Mat3::Zero();
  for (int j = 0; j < c.count; ++j) s.noalias() += c.weight[j] * StaticResponse(u, c.unique[j]);
  return s;
}

Mat3 ProxyContact::SurfaceTurn(const Contact& ck, const Contact& cl) const {
  // d n_k from the static motion of ck's own nodes under a force change on cl (per newton).
  if (ck.count == 2) {
    // An edge turns by (dx_1 - dx_0) across it; the normal follows: -e (n . de).
    const Mat3 spread = NodeToContact(ck.unique[1], cl) - NodeToContact(ck.unique[0], cl);
    return -(ck.edge * ck.normal.transpose()) * spread / ck.side[0].norm();
  }
  if (ck.count == 3) {
    // A triangle's normal: P d((b - a) x (c - a)) / |(b - a) x (c - a)|.
    const Mat3 s0 = NodeToContact(ck.unique[0], cl);
    const Mat3 db = NodeToContact(ck.unique[1], cl) - s0, dc = NodeToContact(ck.unique[2], cl) - s0;
    const auto cross = [](const Vec3& v) {
      Mat3 m;
      m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
      return m;
    };
    const Vec3 area = ck.side[0].cross(ck.side[1]);
    const Mat3 p = Mat3::Identity() - ck.normal * ck.normal.transpose();
    // The face normal points out of the body; the contact's normal n points from the tool to
    // the body, the other way.
    const double sign = area.dot(ck.normal) > 0 ? 1.0 : -1.0;
    return sign * p * (cross(ck.side[0]) * dc - cross(ck.side[1]) * db) / area.norm();
  }
  return Mat3::Zero();
}

Mat3 ProxyContact::StaticStiffness(double coupling_n_per_m, double radius_m) {
  // Linearised statics of the strongest pushing contacts (active_) at a fixed active set, for a
  // move dx_d of the device. Unknowns per contact: its point's motion relative to the proxy
  // u_k, its normal force change dlambda_k and its normal's turn dn_k; and the proxy's move dc:
  //   u_k = sum_l S_kl df_l - dc,   df_l = n_l dlambda_l + lambda_l dn_l   (the body's statics)
  //   n_k . u_k = 0                                                      (the gaps stay closed)
  //   dn_k = P_k u_k / d_k + sum_l M_kl df_l                             (the normals turn)
  //   k_c dc + sum_l df_l = k_c dx_d                                     (the massless proxy)
  // P_k: the directions in which the tool's motion turns the normal (every tangent at a node,
  // the one across an edge, none inside a triangle; d the distance from the tool's axis);
  // M_kl: the turn of an edge or triangle itself as its nodes move under the force change
  // (SurfaceTurn). The force on the device is dF = -sum df_l = k_c (dc - dx_d):
  // K = k_c (dc/dx_d - I).
  if (active_.empty()) return Mat3::Zero();
  const auto stronger = [&](int a, int b) {
    return contacts_[a].normal.dot(contacts_[a].lambda) >
           contacts_[b].normal.dot(contacts_[b].lambda);
  };
  std::sort(active_.begin(), active_.end(), stronger);
  const int a = std::min(static_cast<int>(active_.size()), kStiffnessContacts);
  // Columns: u (3a), dlambda (a), dn (3a), dc (3); rows in the order of the equations above.
  const int lambda0 = 3 * a, turn0 = 4 * a, proxy0 = 7 * a, n = 7 * a + 3;
  Eigen::MatrixXd& m = stiffness_system_;
  m.topLeftCorner(n, n).setZero();
  for (int k = 0; k < a; ++k) {
    const Contact& ck = contacts_[active_[k]];
    Mat3 tool_turn = Mat3::Zero();
    if (ck.count < 3) tool_turn = Mat3::Identity() - ck.normal * ck.normal.transpose();
    if (ck.count == 2) tool_turn -= ck.edge * ck.edge.transpose();
    tool_turn /= radius_m + std::max(ck.gap, 0.0);
    m.block<3, 3>(3 * k, 3 * k).setIdentity();
    m.block<3, 3>(3 * k, proxy0).setIdentity();
    m.block<1, 3>(lambda0 + k, 3 * k) = ck.normal.transpose();
    m.block<3, 3>(turn0 + 3 * k, turn0 + 3 * k).setIdentity();
    m.block<3, 3>(turn0 + 3 * k, 3 * k) = -tool_turn;
    for (int l = 0; l < a; ++l) {
      const Contact& cl = contacts_[active_[l]];
      const double lambda_l = cl.normal.dot(cl.lambda);
      // df_l = n_l dlambda_l + lambda_l dn_l, as it enters each equation through a 3x3 map.
      const auto add_force = [&](int row, const Mat3& map) {
        m.block<3, 1>(row, lambda0 + l) += map * cl.normal;
        m.block<3, 3>(row, turn0 + 3 * l) += lambda_l * map;
      };
      add_force(3 * k, -StaticBlock(ck, cl));
      add_force(turn0 + 3 * k, -SurfaceTurn(ck, cl));
      if (k == 0) add_force(proxy0, Mat3::Identity());
    }
  }
  m.block<3, 3>(proxy0, proxy0) = coupling_n_per_m * Mat3::Identity();
  Eigen::MatrixXd& rhs = stiffness_rhs_;
  rhs.topRows(n).setZero();
  rhs.block<3, 3>(proxy0, 0) = coupling_n_per_m * Mat3::Identity();
  if (!LuInPlace(&m, n, stiffness_pivots_.data())) return Mat3::Zero();
  LuSolveInPlace(m, n, stiffness_pivots_.data(), &rhs);
  return coupling_n_per_m * (rhs.block<3, 3>(proxy0, 0) - Mat3::Identity());
}

}  // namespace hapfem
