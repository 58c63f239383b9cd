#include "mesher/surface_check.h"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <vector>

#include "mesher/self_intersection.h"
#include "solver/io/input_error.h"
#include "solver/tet_mesh.h"

namespace hapfem::mesher {
namespace {

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int Find(int i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void Join(int a, int b) { parent_[Find(a)] = Find(b); }

 private:
  std::vector<int> parent_;
};

struct Edge {
  int a, b;  // vertices, a < b
  int triangle;
  bool forward;  // the triangle runs a -> b
  bool operator<(const Edge& o) const {
    return a != o.a ? a < o.a : (b != o.b ? b < o.b : triangle < o.triangle);
  }
};

std::string Point(const Vec3& p) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.6g, %.6g, %.6g)", p.x(), p.y(), p.z());
  return text;
}

std::string DescribeEdge(const SurfaceMesh& s, const Edge& e) {
  return "the edge " + Point(s.vertices_m[e.a]) + " - " + Point(s.vertices_m[e.b]) + " m of " +
         DescribeTriangle(s, e.triangle);
}

[[noreturn]] void Fail(const std::string& source, const std::string& what) {
  io::ThrowInputError(source, 0, what);
}

}  // namespace

SurfaceSummary CheckSurface(const SurfaceMesh& s, const std::string& source) {
  const int n = static_cast<int>(s.triangles.size());
  if (n == 0) Fail(source, "holds no triangle");
  const double diagonal = BoundsOf(s).diagonal_m();

  // Triangles without area.
  for (int t = 0; t < n; ++t) {
    const Triangle& tri = s.triangles[t];
    const Vec3 normal = (s.vertices_m[tri[1]] - s.vertices_m[tri[0]])
                            .cross(s.vertices_m[tri[2]] - s.vertices_m[tri[0]]);
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] ||
        !(normal.norm() > 1e-14 * diagonal * diagonal)) {
      Fail(source, DescribeTriangle(s, t) +
                       " has no area (two corners coincide or all three lie on a line); "
                       "remove it, e.g. with MeshLab's 'Remove Zero Area Faces'");
    }
  }

  // Edges: each must border exactly two triangles that run it in opposite directions.
  std::vector<Edge> edges;
  edges.reserve(3 * static_cast<size_t>(n));
  for (int t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = s.triangles[t][k], b = s.triangles[t][(k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b), t, a < b});
    }
  }
  std::sort(edges.begin(), edges.end());
  int open = 0, crowded = 0;
  const Edge* first_open = nullptr;
  const Edge* first_crowded = nullptr;
  const Edge* first_misoriented = nullptr;
  UnionFind shells(n);
  UnionFind fans(3 * static_cast<size_t>(n));  // (triangle, corner) joined around each vertex
  const auto corner = [&](int t, int v) {
    const Triangle& tri = s.triangles[t];
    return 3 * t + (tri[0] == v ? 0 : (tri[1] == v ? 1 : 2));
  };
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b) ++j;
    if (j - i == 1) {
      if (open++ == 0) first_open = &edges[i];
    } else if (j - i > 2) {
      if (crowded++ == 0) first_crowded = &edges[i];
    } else {
      const Edge &e = edges[i], &f = edges[i + 1];
      if (e.forward == f.forward && !first_misoriented) first_misoriented = &e;
      shells.Join(e.triangle, f.triangle);
      fans.Join(corner(e.triangle, e.a), corner(f.triangle, e.a));
      fans.Join(corner(e.triangle, e.b), corner(f.triangle, e.b));
    }
    i = j;
  }
  if (first_open) {
    Fail(source, "is not closed: " + std::to_string(open) +
                     " edges border one triangle only (holes), the first " +
                     DescribeEdge(s, *first_open) +
                     "; close the holes (e.g. MeshLab's 'Close Holes') so that the surface "
                     "encloses a solid");
  }
  if (first_crowded) {
    Fail(source, "is not manifold: " + std::to_string(crowded) +
                     " edges border three or more triangles, the first " +
                     DescribeEdge(s, *first_crowded) +
                     "; separate the parts that meet there (each edge must join two triangles)");
  }
  // A vertex whose triangles form two fans: two parts touch at a point.
  std::vector<int> fan_of(s.vertices_m.size(), -1);
  for (int t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int v = s.triangles[t][k];
      const int fan = fans.Find(3 * t + k);
      if (fan_of[v] == -1) {
        fan_of[v] = fan;
      } else if (fan_of[v] != fan) {
        Fail(source, "is not manifold: two parts touch at the vertex " + Point(s.vertices_m[v]) +
                         " m (of " + DescribeTriangle(s, t) +
                         "); move them apart or join them with an edge");
      }
    }
  }
  if (first_misoriented) {
    Fail(source, "is not consistently oriented: two triangles that share " +
                     DescribeEdge(s, *first_misoriented) +
                     " run it in the same direction, so one faces in and one out; orient the "
                     "faces (e.g. MeshLab's 'Re-Orient all faces coherently')");
  }

  // Shells: each must enclose a positive volume (normals outward).
  SurfaceSummary summary;
  summary.triangles = n;
  summary.shell_of_triangle.resize(n);
  std::vector<int> shell_index(n, -1);
  std::vector<std::vector<int>> shell_triangles;
  std::vector<double> shell_volume;
  for (int t = 0; t < n; ++t) {
    const int root = shells.Find(t);
    if (shell_index[root] == -1) {
      shell_index[root] = static_cast<int>(shell_triangles.size());
      shell_triangles.emplace_back();
      shell_volume.push_back(0.0);
    }
    const int k = shell_index[root];
    summary.shell_of_triangle[t] = k;
    shell_triangles[k].push_back(t);
    const Triangle& tri = s.triangles[t];
    const Vec3 &a = s.vertices_m[tri[0]], &b = s.vertices_m[tri[1]], &c = s.vertices_m[tri[2]];
    shell_volume[k] += SignedTetVolume(Vec3::Zero(), a, b, c);  // the cone from the origin
    summary.area_m2 += 0.5 * (b - a).cross(c - a).norm();
  }
  for (size_t k = 0; k < shell_triangles.size(); ++k) {
    if (!(shell_volume[k] > 0)) {
      char volume[64];
      std::snprintf(volume, sizeof volume, "%.6g", shell_volume[k]);
      Fail(source, "faces inward: the shell of " + DescribeTriangle(s, shell_triangles[k][0]) +
                       " encloses " + volume +
                       " m^3 with its normals as given; reverse them (hapfem-mesh "
                       "--flip-normals)");
    }
    summary.volume_m3 += shell_volume[k];
  }
  if (const auto crossing = FindCrossingTriangles(s)) {
    Fail(source, "intersects itself: " + DescribeTriangle(s, crossing->first) + " crosses " +
                     DescribeTriangle(s, crossing->second) +
                     "; repair the surface (e.g. MeshLab's 'Select Self Intersecting Faces', "
                     "then remove and close the holes)");
  }
  for (size_t a = 0; a < shell_triangles.size(); ++a) {
    for (size_t b = 0; b < shell_triangles.size(); ++b) {
      if (a == b) continue;
      const Vec3& p = s.vertices_m[s.triangles[shell_triangles[b][0]][0]];
      if (Encloses(s, shell_triangles[a], p)) {
        Fail(source, "has a shell inside another (the shell of " +
                         DescribeTriangle(s, shell_triangles[b][0]) + " is inside that of " +
                         DescribeTriangle(s, shell_triangles[a][0]) +
                         "): cavities are not supported; mesh the parts separately");
      }
    }
  }
  summary.shells = static_cast<int>(shell_triangles.size());
  summary.vertices = static_cast<int>(
      std::count_if(fan_of.begin(), fan_of.end(), [](int fan) { return fan != -1; }));
  return summary;
}

void FlipNormals(SurfaceMesh* surface) {
  for (Triangle& t : surface->triangles) std::swap(t[1], t[2]);
}

}  // namespace hapfem::mesher
