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

Mat3 ProxyContact::StaticStiffness(double coupling_n_per_m, double radius_m) {
  // Linearised statics of the strongest pushing contacts (active_) at a fixed active set, for a
  // move dx_d of the device. Unknowns: the relative motion u_k = dx_k - dc of each contact
  // point and the proxy, the normal force changes dlambda_k, the proxy's move dc:
  //   u_k = sum_l S_kl df_l - dc,   df_l = n_l dlambda_l + lambda_l dn_l   (the body's statics)
  //   n_k . u_k = 0                                                      (the gaps stay closed)
  //   k_c dc + sum_l df_l = k_c dx_d                                     (the massless proxy)
  // with the normals turning with the relative motion, dn_k = P_k u_k / d_k (d: the distance
  // from the tool's axis; P_k the directions the point cannot slide along: every tangent at a
  // node, the one across an edge, none inside a triangle). The force on the device is
  // dF = -sum df_l = k_c (dc - dx_d): K = k_c (dc/dx_d - I).
  if (active_.empty()) return Mat3::Zero();
  const auto stronger = [&](int a, int b) {
    return contacts_[a].normal.dot(contacts_[a].lambda) >
           contacts_[b].normal.dot(contacts_[b].lambda);
  };
  std::sort(active_.begin(), active_.end(), stronger);
  const int a = std::min(static_cast<int>(active_.size()), kStiffnessContacts);
  const int n = 4 * a + 3, lambda0 = 3 * a, proxy0 = 4 * a;
  Eigen::MatrixXd& m = stiffness_system_;
  m.topLeftCorner(n, n).setZero();
  for (int k = 0; k < a; ++k) {
    const Contact& ck = contacts_[active_[k]];
    m.block<3, 3>(3 * k, 3 * k).setIdentity();
    m.block<3, 3>(3 * k, proxy0).setIdentity();
    m.block<1, 3>(lambda0 + k, 3 * k) = ck.normal.transpose();
    for (int l = 0; l < a; ++l) {
      const Contact& cl = contacts_[active_[l]];
      Mat3 turning = Mat3::Zero();
      if (cl.count < 3) turning = Mat3::Identity() - cl.normal * cl.normal.transpose();
      if (cl.count == 2) turning -= cl.edge * cl.edge.transpose();
      turning *= cl.normal.dot(cl.lambda) / (radius_m + std::max(cl.gap, 0.0));
      const Mat3 s = StaticBlock(ck, cl);
      m.block<3, 3>(3 * k, 3 * l) -= s * turning;
      m.block<3, 1>(3 * k, lambda0 + l) -= s * cl.normal;
      if (k == 0) {
        m.block<3, 3>(proxy0, 3 * l) += turning;
        m.block<3, 1>(proxy0, lambda0 + l) += cl.normal;
      }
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
