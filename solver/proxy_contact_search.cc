// ProxyContact: finding the contacts of each proxy with the surface.
#include "solver/proxy_contact.h"

#include <algorithm>
#include <cmath>

namespace hapfem {
namespace {

// A triangle's closest point nearer than this (in barycentric weight) to an edge belongs to
// the edge's contact, and one near two edges (a corner) to the node's.
constexpr double kInteriorWeight = 0.02;

}  // namespace

void ProxyContact::FindContacts(std::span<const ProbeDrive> probes, const Eigen::VectorXd& x) {
  contacts_.clear();
  for (size_t p = 0; p < probes.size() && p < proxies_.size(); ++p) {
    const Proxy& q = proxies_[p];
    if (!q.active) continue;
    if (q.held_count > 0) {  // grasping: the held points, nothing else
      AddHeldContacts(static_cast<int>(p), probes[p], x);
      continue;
    }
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
          c.side[0] = b - a;
          c.side[1] = cpos - a;
        } else {
          double sum = 0.0;
          for (int i = 0; i < 3; ++i) {
            if (w[i] < kInteriorWeight) continue;
            c.node[c.count] = tri[i];
            c.weight[c.count++] = w[i];
            sum += w[i];
          }
          for (int i = 0; i < 2; ++i) c.weight[i] /= sum;
          c.side[0] = NodeOf(x, c.node[1]) - NodeOf(x, c.node[0]);
          c.edge = c.side[0].normalized();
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
