#include "mesher/self_intersection.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "mesher/uniform_grid.h"

namespace hapfem::mesher {
namespace {

struct Box {
  Vec3 min, max;
};

// (b - a) . ((c - a) x (d - a)) with values within `zero` of 0 taken as 0: the sign of d
// against the plane through a, b, c.
int Orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double zero) {
  const double det = (b - a).dot((c - a).cross(d - a));
  return det > zero ? 1 : (det < -zero ? -1 : 0);
}

// Whether segment pq passes through triangle abc: p and q strictly on either side of its
// plane, and the line pq inside or on its three edges (through an edge or a corner still
// crosses). An endpoint on the plane does not count, so neighbours sharing a corner or an
// edge never do.
bool SegmentCrosses(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c,
                    double zero) {
  if (Orientation(a, b, c, p, zero) * Orientation(a, b, c, q, zero) >= 0) return false;
  const int s1 = Orientation(p, q, a, b, zero), s2 = Orientation(p, q, b, c, zero),
            s3 = Orientation(p, q, c, a, zero);
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
}

bool TrianglesCross(const SurfaceMesh& s, int i, int j, double zero) {
  const auto& v = s.vertices_m;
  const Triangle& t = s.triangles[i];
  const Triangle& u = s.triangles[j];
  for (int k = 0; k < 3; ++k) {
    if (SegmentCrosses(v[t[k]], v[t[(k + 1) % 3]], v[u[0]], v[u[1]], v[u[2]], zero)) return true;
    if (SegmentCrosses(v[u[k]], v[u[(k + 1) % 3]], v[t[0]], v[t[1]], v[t[2]], zero)) return true;
  }
  return false;
}

bool Overlap(const Box& a, const Box& b) {
  return (a.min.array() <= b.max.array()).all() && (b.min.array() <= a.max.array()).all();
}

}  // namespace

std::optional<std::pair<int, int>> FindCrossingTriangles(const SurfaceMesh& s) {
  const int n = static_cast<int>(s.triangles.size());
  if (n < 2) return std::nullopt;
  const Bounds bounds = BoundsOf(s);
  const double diagonal = std::max(bounds.diagonal_m(), 1e-300);
  // Orientation determinants are volumes: below 1e-12 of the body's scale cubed is a touch.
  const double zero = 1e-12 * diagonal * diagonal * diagonal;

  std::vector<Box> boxes(n);
  double extent_sum = 0;
  for (int i = 0; i < n; ++i) {
    const Triangle& t = s.triangles[i];
    const Vec3 &a = s.vertices_m[t[0]], &b = s.vertices_m[t[1]], &c = s.vertices_m[t[2]];
    boxes[i] = {a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c)};
    extent_sum += (boxes[i].max - boxes[i].min).maxCoeff();
  }
  // Cells about the size of a triangle, at most a few per triangle.
  const Vec3 span = (bounds.max_m - bounds.min_m).cwiseMax(Vec3::Constant(1e-300));
  double cell = std::max(extent_sum / n, 1e-300);
  while ((span / cell).array().ceil().prod() > 8.0 * n) cell *= 1.5;
  UniformGrid grid(bounds.min_m, bounds.max_m, cell);
  grid.Fill(n, [&](int i) { return std::pair{boxes[i].min, boxes[i].max}; });
  for (size_t c = 0; c < grid.cell_count(); ++c) {
    const std::span<const int32_t> in_cell = grid.Items(c);
    for (size_t a = 0; a < in_cell.size(); ++a) {
      for (size_t b = a + 1; b < in_cell.size(); ++b) {
        const int i = in_cell[a], j = in_cell[b];
        if (!Overlap(boxes[i], boxes[j])) continue;
        // A pair shares several cells: test it only in the first they share.
        if (grid.Index(grid.CellOf(boxes[i].min.cwiseMax(boxes[j].min))) != c) continue;
        if (TrianglesCross(s, i, j, zero)) return std::make_pair(std::min(i, j), std::max(i, j));
      }
    }
  }
  return std::nullopt;
}

}  // namespace hapfem::mesher
