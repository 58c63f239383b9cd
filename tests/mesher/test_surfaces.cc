#include "test_surfaces.h"

#include <cstdint>
#include <cstring>
#include <map>
#include <sstream>

namespace hapfem::mesher::testing {

SurfaceMesh Icosphere(double radius_m, int subdivisions, const Vec3& center_m) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Triangle> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                             {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                             {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                             {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (Vec3& p : v) p.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> middle;
    const auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto [it, added] = middle.try_emplace(key, static_cast<int>(v.size()));
      if (added) v.push_back((v[a] + v[b]).normalized());
      return it->second;
    };
    std::vector<Triangle> finer;
    for (const Triangle& tri : f) {
      const int ab = mid(tri[0], tri[1]), bc = mid(tri[1], tri[2]), ca = mid(tri[2], tri[0]);
      finer.insert(finer.end(),
                   {{tri[0], ab, ca}, {tri[1], bc, ab}, {tri[2], ca, bc}, {ab, bc, ca}});
    }
    f = finer;
  }
  SurfaceMesh s;
  for (const Vec3& p : v) s.vertices_m.push_back(center_m + radius_m * p);
  s.triangles = f;
  return s;
}

SurfaceMesh Joined(const SurfaceMesh& a, const SurfaceMesh& b) {
  SurfaceMesh s = a;
  const int offset = static_cast<int>(a.vertices_m.size());
  s.vertices_m.insert(s.vertices_m.end(), b.vertices_m.begin(), b.vertices_m.end());
  for (Triangle t : b.triangles) {
    for (int& v : t) v += offset;
    s.triangles.push_back(t);
  }
  return s;
}

std::string StlAscii(const SurfaceMesh& s) {
  std::ostringstream out;
  out.precision(17);
  out << "solid test\n";
  for (const Triangle& t : s.triangles) {
    out << " facet normal 0 0 0\n  outer loop\n";
    for (int v : t) {
      const Vec3& p = s.vertices_m[v];
      out << "   vertex " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid test\n";
  return out.str();
}

std::string StlBinary(const SurfaceMesh& s) {
  std::string out(80, ' ');  // header
  const auto put = [&](const void* data, size_t bytes) {
    out.append(static_cast<const char*>(data), bytes);
  };
  const uint32_t count = static_cast<uint32_t>(s.triangles.size());
  put(&count, 4);
  for (const Triangle& t : s.triangles) {
    const float normal[3] = {0, 0, 0};
    put(normal, sizeof normal);
    for (int v : t) {
      const float p[3] = {static_cast<float>(s.vertices_m[v].x()),
                          static_cast<float>(s.vertices_m[v].y()),
                          static_cast<float>(s.vertices_m[v].z())};
      put(p, sizeof p);
    }
    const uint16_t attributes = 0;
    put(&attributes, 2);
  }
  return out;
}

std::string Obj(const SurfaceMesh& s) {
  std::ostringstream out;
  out.precision(17);
  for (const Vec3& p : s.vertices_m) out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const Triangle& t : s.triangles)
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  return out.str();
}

std::string PlyAscii(const SurfaceMesh& s) {
  std::ostringstream out;
  out.precision(17);
  out << "ply\nformat ascii 1.0\nelement vertex " << s.vertices_m.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face "
      << s.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& p : s.vertices_m) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const Triangle& t : s.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  return out.str();
}

}  // namespace hapfem::mesher::testing
