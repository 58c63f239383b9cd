// ProxyContact: what each probe is told (force, torque, contacts, static stiffness).
#include "solver/proxy_contact.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/dense_solve.h"
#include "solver/probe_tool.h"

namespace hapfem {

void ProxyContact::Report(std::span<const ProbeDrive> probes, const Eigen::VectorXd& x,
                          std::span<ProbeResult> results) {
  const int m = static_cast<int>(contacts_.size());
  for (size_t p = 0; p < results.size(); ++p) {
    ProbeResult& r = results[p];
    r = ProbeResult();
    if (p >= proxies_.size()) continue;
    r.waiting_for_clearance = proxies_[p].waiting;
    if (!proxies_[p].active) continue;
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
      // Pushing contacts, and held points that carry a force (a grasp may pull).
      if (c.held ? c.lambda.isZero(0.0) : !(normal_force > 0)) continue;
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
      while (at > 0 && std::abs(r.contacts[at - 1].force_n) < std::abs(normal_force)) --at;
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

    r.grasping = q.held_count > 0;
    if (r.grasping) {
      r.stiffness_n_per_m = GraspStiffness(static_cast<int>(p), drive.coupling.stiffness_n_per_m);
      // Past the release force the grasp lets go (from the next step) until the grasp is let up.
      if (r.force_n.norm() > settings_.grasp_release_n) {
        q.held_count = 0;
        q.released = true;
      }
    } else {
      r.stiffness_n_per_m =
          StaticStiffness(drive.coupling.stiffness_n_per_m, drive.tool.radius_m, x);
    }
  }
}

Mat3 ProxyContact::ToolTurn(const Contact& c, const Eigen::VectorXd& x, double radius_m) const {
  // The turn of the normal as the tool moves relative to the body (held still): the central
  // difference, over kTurnSecantM, of the direction from the nearest point of the surface
  // around the contact's nodes to the tool's axis. P / d at a sharp node, the same across an
  // edge, none inside a face; where the surface is nearly flat around a node the contact
  // passes to the faces within a few micrometres, and the secant says so where the tangent
  // P / d would not (the tool balanced on a point).
  Vec3 point = Vec3::Zero();
  for (int i = 0; i < c.count; ++i) point += c.weight[i] * NodeOf(x, c.node[i]);
  const Vec3 axis = point - (radius_m + std::max(c.gap, 0.0)) * c.normal;
  const auto away_from_surface = [&](const Vec3& p) {
    double nearest = std::numeric_limits<double>::infinity();
    Vec3 direction = -c.normal;
    for (int i = 0; i < c.count; ++i) {
      for (int k = triangle_offsets_[c.node[i]]; k < triangle_offsets_[c.node[i] + 1]; ++k) {
        const Triangle& t = triangles_[triangle_indices_[k]];
        double weights[3];
        const Vec3 q =
            ClosestPointOnTriangle(p, NodeOf(x, t[0]), NodeOf(x, t[1]), NodeOf(x, t[2]), weights);
        const double distance = (p - q).norm();
        if (distance < nearest && distance > 0) {
          nearest = distance;
          direction = (p - q) / distance;
        }
      }
    }
    return direction;
  };
  Mat3 turn;
  for (int j = 0; j < 3; ++j) {
    const Vec3 step = kTurnSecantM * Vec3::Unit(j);
    // n = -(away from the surface); the tool moving by +step is u = -step relative to it.
    turn.col(j) =
        (away_from_surface(axis + step) - away_from_surface(axis - step)) / (2 * kTurnSecantM);
  }
  return turn;
}

void ProxyContact::WeightGradients(const Contact& c, Vec3 gradient[3]) {
  // d weight_j = gradient_j . v for a slide v of the body point along the surface.
  for (int j = 0; j < 3; ++j) gradient[j] = Vec3::Zero();
  if (c.count == 2) {
    gradient[1] = c.edge / c.side[0].norm();
    gradient[0] = -gradient[1];
  } else if (c.count == 3) {
    // The barycentric gradients of the triangle (node 0, node 0 + side 0, node 0 + side 1).
    const Vec3 area = c.side[0].cross(c.side[1]);
    const double area2 = area.squaredNorm();
    gradient[1] = c.side[1].cross(area) / area2;
    gradient[2] = area.cross(c.side[0]) / area2;
    gradient[0] = -gradient[1] - gradient[2];
  }
}

Mat3 ProxyContact::SurfaceTurn(const Contact& ck, const Mat3 node_motion[3]) {
  // d n_k from the motion of ck's own nodes (node_motion[i]: of node i, per unit input).
  if (ck.count == 2) {
    // An edge turns by (dx_1 - dx_0) across it; the normal follows: -e (n . de).
    return -(ck.edge * ck.normal.transpose()) * (node_motion[1] - node_motion[0]) /
           ck.side[0].norm();
  }
  if (ck.count == 3) {
    // A triangle's normal: P d((b - a) x (c - a)) / |(b - a) x (c - a)|.
    const Mat3 db = node_motion[1] - node_motion[0], dc = node_motion[2] - node_motion[0];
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

Mat3 ProxyContact::StaticStiffness(double coupling_n_per_m, double radius_m,
                                   const Eigen::VectorXd& x) {
  // Linearised statics of the strongest pushing contacts (active_) at a fixed active set, for a
  // move dx_d of the device. Unknowns per contact: its point's motion relative to the proxy
  // u_k, its normal force change dlambda_k and its normal's turn dn_k; and the proxy's move dc:
  //   u_k = sum_l (S_kl df_l - G_kl u_l) - dc,  df_l = n_l dlambda_l + lambda_l dn_l  (statics)
  //   n_k . u_k = 0                                                      (the gaps stay closed)
  //   dn_k = N_k u_k + sum_l (M_kl df_l - T_kl u_l)                      (the normals turn)
  //   k_c dc + sum_l df_l = k_c dx_d                                     (the massless proxy)
  // S: the static compliance between the contacts' points. G_kl: the tool slides along the
  // surface by -u_l relative to the body, and contact l's force f_l moves with it to other
  // weights of its nodes; G_kl is the motion of point k per unit slide (a cantilever is softer
  // further out: most of dF along the surface). N_k: the turn of the normal as the tool moves
  // over the surface held still (ToolTurn); M_kl and T_kl: the turn of an edge or triangle itself
  // as its nodes move under the force change and under the slide (SurfaceTurn). The force on
  // the device is dF = -sum df_l = k_c (dc - dx_d): K = k_c (dc/dx_d - I).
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
  Vec3 gradients[kStiffnessContacts][3];
  for (int l = 0; l < a; ++l) WeightGradients(contacts_[active_[l]], gradients[l]);
  for (int k = 0; k < a; ++k) {
    const Contact& ck = contacts_[active_[k]];
    const Mat3 tool_turn = ToolTurn(ck, x, radius_m);
    m.block<3, 3>(3 * k, 3 * k).setIdentity();
    m.block<3, 3>(3 * k, proxy0).setIdentity();
    m.block<1, 3>(lambda0 + k, 3 * k) = ck.normal.transpose();
    m.block<3, 3>(turn0 + 3 * k, turn0 + 3 * k).setIdentity();
    m.block<3, 3>(turn0 + 3 * k, 3 * k) = -tool_turn;
    for (int l = 0; l < a; ++l) {
      const Contact& cl = contacts_[active_[l]];
      const double lambda_l = cl.normal.dot(cl.lambda);
      // The motion of ck's nodes per unit force on cl and per unit slide of cl, from the same
      // node-to-node blocks.
      const Vec3* gradient = gradients[l];
      Mat3 by_force[3], by_slide[3];
      Mat3 point_by_force = Mat3::Zero(), point_by_slide = Mat3::Zero();
      for (int i = 0; i < ck.count; ++i) {
        by_force[i] = by_slide[i] = Mat3::Zero();
        for (int j = 0; j < cl.count; ++j) {
          const Mat3 s_ij = StaticResponse(ck.unique[i], cl.unique[j]);
          by_force[i].noalias() += cl.weight[j] * s_ij;
          by_slide[i].noalias() += s_ij * cl.lambda * gradient[j].transpose();
        }
        point_by_force.noalias() += ck.weight[i] * by_force[i];
        point_by_slide.noalias() += ck.weight[i] * by_slide[i];
      }
      // df_l = n_l dlambda_l + lambda_l dn_l, as it enters each equation through a 3x3 map.
      const auto add_force = [&](int row, const Mat3& map) {
        m.block<3, 1>(row, lambda0 + l) += map * cl.normal;
        m.block<3, 3>(row, turn0 + 3 * l) += lambda_l * map;
      };
      add_force(3 * k, -point_by_force);
      add_force(turn0 + 3 * k, -SurfaceTurn(ck, by_force));
      if (k == 0) add_force(proxy0, Mat3::Identity());
      m.block<3, 3>(3 * k, 3 * l) += point_by_slide;
      m.block<3, 3>(turn0 + 3 * k, 3 * l) += SurfaceTurn(ck, by_slide);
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
