#include "mesher/tet_embedding.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mesher/uniform_grid.h"
#include "solver/probe_tool.h"

namespace hapfem::mesher {
namespace {

// A face of exactly one tet: the mesh's surface, with the tet under it.
struct BoundaryFace {
  std::array<int32_t, 3> nodes;
  int tet;
};

std::vector<BoundaryFace> BoundaryFaces(const TetMesh& mesh) {
  std::vector<BoundaryFace> faces;
  for (int t = 0; t < mesh.num_tets(); ++t) {
    const Tet& tet = mesh.tets()[t];
    for (int k = 0; k < 4; ++k) {
      if (mesh.tet_neighbor(t, k) != -1) continue;
      faces.push_back({{tet[(k + 1) % 4], tet[(k + 2) % 4], tet[(k + 3) % 4]}, t});
    }
  }
  return faces;
}

std::array<double, 4> Barycentric(const TetMesh& mesh, int t, const Vec3& p) {
  const Tet& tet = mesh.tets()[t];
  const std::vector<Vec3>& x = mesh.rest_positions();
  Mat3 edges;
  edges << x[tet[1]] - x[tet[0]], x[tet[2]] - x[tet[0]], x[tet[3]] - x[tet[0]];
  const Vec3 w = edges.inverse() * (p - x[tet[0]]);
  return {1.0 - w.sum(), w[0], w[1], w[2]};
}

// The containing tet with the largest smallest weight (a point on a shared face is in both).
TetBinding Locate(const TetMesh& mesh, const UniformGrid& grid, const Vec3& p) {
  constexpr double kInside = -1e-9;
  const std::array<int, 3> c = grid.CellOf(p);
  TetBinding best;
  double best_min = kInside;
  for (const int32_t t : grid.Items(grid.Index(c[0], c[1], c[2]))) {
    const std::array<double, 4> w = Barycentric(mesh, t, p);
    const double least = *std::min_element(w.begin(), w.end());
    if (least >= best_min) {
      best_min = least;
      best = {t, w};
    }
  }
  return best;
}

// The nearest boundary face: rings of cells around p's cell, stopped once every cell not yet
// visited is farther than the best face (a cell r rings out is at least (r - 1) cells away, and
// a point outside the grid is at least as far from it as its projection onto the grid is).
std::pair<int, double> NearestFace(const TetMesh& mesh, const std::vector<BoundaryFace>& faces,
                                   const UniformGrid& grid, const Vec3& p) {
  const std::vector<Vec3>& x = mesh.rest_positions();
  const std::array<int, 3> c = grid.CellOf(p);
  const int max_ring = std::max({grid.dim(0), grid.dim(1), grid.dim(2)});
  int best = -1;
  double best_m = std::numeric_limits<double>::infinity();
  const auto visit = [&](int i, int j, int k) {
    for (const int32_t f : grid.Items(grid.Index(i, j, k))) {
      const std::array<int32_t, 3>& n = faces[f].nodes;
      double weights[3];
      const double d = (ClosestPointOnTriangle(p, x[n[0]], x[n[1]], x[n[2]], weights) - p).norm();
      if (d < best_m) {
        best_m = d;
        best = f;
      }
    }
  };
  for (int r = 0; r <= max_ring; ++r) {
    // The shell of cells r rings out (within the grid): whole planes at k = c +- r, rows at
    // j = c +- r, and the two ends of every other row.
    const int k0 = std::max(0, c[2] - r), k1 = std::min(grid.dim(2) - 1, c[2] + r);
    const int j0 = std::max(0, c[1] - r), j1 = std::min(grid.dim(1) - 1, c[1] + r);
    const int i0 = std::max(0, c[0] - r), i1 = std::min(grid.dim(0) - 1, c[0] + r);
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j) {
        if (std::abs(k - c[2]) == r || std::abs(j - c[1]) == r) {
          for (int i = i0; i <= i1; ++i) visit(i, j, k);
        } else {
          if (c[0] - r >= 0) visit(c[0] - r, j, k);
          if (r > 0 && c[0] + r < grid.dim(0)) visit(c[0] + r, j, k);
        }
      }
    if (best >= 0 && best_m <= r * grid.cell_m()) break;
  }
  return {best, best_m};
}

}  // namespace

TetEmbedding EmbedPoints(const TetMesh& mesh, std::span<const Vec3> points_m) {
  const std::vector<Vec3>& x = mesh.rest_positions();
  const Vec3 lo = mesh.bounds_min(), hi = mesh.bounds_max();
  // About two tets' edge per cell: a few tets and faces each.
  const double cell_m = std::max(2.0 * std::cbrt(mesh.total_rest_volume() / mesh.num_tets()),
                                 1e-3 * (hi - lo).maxCoeff());
  UniformGrid tet_grid(lo, hi, cell_m);
  tet_grid.Fill(mesh.num_tets(), [&](int t) {
    const Tet& tet = mesh.tets()[t];
    Vec3 a = x[tet[0]], b = x[tet[0]];
    for (int k = 1; k < 4; ++k) {
      a = a.cwiseMin(x[tet[k]]);
      b = b.cwiseMax(x[tet[k]]);
    }
    return std::pair{a, b};
  });
  const std::vector<BoundaryFace> faces = BoundaryFaces(mesh);
  UniformGrid face_grid(lo, hi, cell_m);
  face_grid.Fill(static_cast<int>(faces.size()), [&](int f) {
    const std::array<int32_t, 3>& n = faces[f].nodes;
    return std::pair{x[n[0]].cwiseMin(x[n[1]]).cwiseMin(x[n[2]]),
                     x[n[0]].cwiseMax(x[n[1]]).cwiseMax(x[n[2]])};
  });

  TetEmbedding out;
  out.bindings.reserve(points_m.size());
  out.surface_distance_m.reserve(points_m.size());
  for (const Vec3& p : points_m) {
    const auto [face, distance_m] = NearestFace(mesh, faces, face_grid, p);
    TetBinding binding = Locate(mesh, tet_grid, p);
    if (binding.tet < 0) {
      ++out.outside_count;
      binding = {faces[face].tet, Barycentric(mesh, faces[face].tet, p)};
    }
    out.bindings.push_back(binding);
    out.surface_distance_m.push_back(distance_m);
  }
  return out;
}

}  // namespace hapfem::mesher
