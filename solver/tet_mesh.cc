#include "solver/tet_mesh.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace hapfem {
namespace {

// A tet whose volume is below this fraction of its longest edge cubed is degenerate
// (a regular tet has 1/(6 sqrt 2) ~ 0.118); its stiffness would be numerically singular.
constexpr double kDegenerateVolumeRatio = 1e-9;

// No coordinate beyond this (1,000 km): volumes and stiffnesses of the products of coordinates
// stay far from overflow, and no haptic scene is that large.
constexpr double kMaxCoordinateM = 1e6;

// Outward faces of a positively oriented tet, indexed by the local vertex they are opposite.
constexpr int kFaceOpposite[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

struct FaceRecord {
  std::array<int32_t, 3> key;  // sorted node indices
  int32_t tet;
  int32_t local;  // local vertex the face is opposite
};

void BuildCsr(int rows, const std::vector<std::vector<int32_t>>& lists,
              std::vector<int32_t>* offsets, std::vector<int32_t>* indices) {
  offsets->assign(rows + 1, 0);
  for (int i = 0; i < rows; ++i) (*offsets)[i + 1] = (*offsets)[i] + lists[i].size();
  indices->clear();
  indices->reserve(offsets->back());
  for (const auto& l : lists) indices->insert(indices->end(), l.begin(), l.end());
}

void CheckNodesAndIndices(const std::vector<Vec3>& x, const std::vector<Tet>& tets) {
  if (tets.empty()) throw MeshError("mesh has no tetrahedra");
  for (int i = 0; i < static_cast<int>(x.size()); ++i) {
    if (!x[i].allFinite()) {
      throw MeshError("node " + std::to_string(i) + ": position is not finite", -1, i);
    }
    if (x[i].cwiseAbs().maxCoeff() > kMaxCoordinateM) {
      std::ostringstream m;
      m << "node " << i << ": coordinate " << x[i].cwiseAbs().maxCoeff()
        << " m out of range (at most " << kMaxCoordinateM << " m from the origin)";
      throw MeshError(m.str(), -1, i);
    }
  }
  const int n = static_cast<int>(x.size());
  for (int t = 0; t < static_cast<int>(tets.size()); ++t) {
    for (int k = 0; k < 4; ++k) {
      const int v = tets[t][k];
      if (v < 0 || v >= n) {
        throw MeshError("tet " + std::to_string(t) + ": node index " + std::to_string(v) +
                            " out of range [0, " + std::to_string(n) + ")",
                        t);
      }
      for (int l = 0; l < k; ++l) {
        if (tets[t][l] == v) {
          throw MeshError(
              "tet " + std::to_string(t) + ": node " + std::to_string(v) + " appears twice", t);
        }
      }
    }
  }
}

void CheckVolumes(const std::vector<Vec3>& x, const std::vector<Tet>& tets) {
  for (int t = 0; t < static_cast<int>(tets.size()); ++t) {
    const Tet& e = tets[t];
    const double volume = SignedTetVolume(x[e[0]], x[e[1]], x[e[2]], x[e[3]]);
    double longest = 0.0;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) longest = std::max(longest, (x[e[a]] - x[e[b]]).norm());
    std::ostringstream msg;
    msg.precision(4);
    if (std::abs(volume) <= kDegenerateVolumeRatio * longest * longest * longest) {
      msg << "tet " << t << ": degenerate (volume " << volume << " m^3, longest edge " << longest
          << " m)";
      throw MeshError(msg.str(), t);
    }
    if (volume < 0) {
      msg << "tet " << t << ": inverted (signed volume " << volume
          << " m^3); vertices must satisfy (x1-x0).((x2-x0)x(x3-x0)) > 0";
      throw MeshError(msg.str(), t);
    }
  }
}

void CheckAllNodesUsed(int num_nodes, const std::vector<Tet>& tets) {
  std::vector<char> used(num_nodes, 0);
  for (const Tet& e : tets)
    for (int v : e) used[v] = 1;
  const auto first = std::find(used.begin(), used.end(), 0);
  if (first == used.end()) return;
  const int node = static_cast<int>(first - used.begin());
  const auto count = std::count(used.begin(), used.end(), 0);
  throw MeshError("node " + std::to_string(node) + " is used by no tetrahedron (" +
                      std::to_string(count) + " unused node(s) in all)",
                  -1, node);
}

int CountConnectedParts(const std::vector<std::array<int32_t, 4>>& neighbors) {
  const int n = static_cast<int>(neighbors.size());
  std::vector<char> seen(n, 0);
  std::vector<int32_t> stack;
  int parts = 0;
  for (int start = 0; start < n; ++start) {
    if (seen[start]) continue;
    ++parts;
    seen[start] = 1;
    stack.push_back(start);
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int nb : neighbors[t]) {
        if (nb >= 0 && !seen[nb]) {
          seen[nb] = 1;
          stack.push_back(nb);
        }
      }
    }
  }
  return parts;
}

// Surface edges used by other than two surface triangles make the surface non-manifold.
void WarnIfNonManifold(const std::vector<Triangle>& surface, std::vector<std::string>* warnings) {
  std::vector<std::pair<int32_t, int32_t>> edges;
  edges.reserve(surface.size() * 3);
  for (const Triangle& tri : surface) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = tri[k], b = tri[(k + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  int bad = 0;
  std::pair<int32_t, int32_t> first_bad{-1, -1};
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i != 2) {
      if (bad++ == 0) first_bad = edges[i];
    }
    i = j;
  }
  if (bad > 0) {
    warnings->push_back("surface is not manifold: " + std::to_string(bad) +
                        " edge(s) are shared by other than two surface triangles (first: nodes " +
                        std::to_string(first_bad.first) + "-" + std::to_string(first_bad.second) +
                        ")");
  }
}

}  // namespace

std::vector<int> SurfaceNodes(const TetMesh& mesh) {
  std::vector<int> nodes;
  for (const Triangle& t : mesh.surface()) nodes.insert(nodes.end(), t.begin(), t.end());
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

double SignedTetVolume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

bool OrientIfUniformlyNegative(const std::vector<Vec3>& x, std::vector<Tet>* tets) {
  if (tets->empty()) return false;
  const int n = static_cast<int>(x.size());
  for (const Tet& e : *tets) {
    for (int v : e)
      if (v < 0 || v >= n) return false;  // Build reports it
    if (!(SignedTetVolume(x[e[0]], x[e[1]], x[e[2]], x[e[3]]) < 0)) return false;
  }
  for (Tet& e : *tets) std::swap(e[2], e[3]);
  return true;
}

TetMesh TetMesh::Build(std::vector<Vec3> rest_positions_m, std::vector<Tet> tets,
                       std::vector<std::string>* warnings) {
  CheckNodesAndIndices(rest_positions_m, tets);
  CheckVolumes(rest_positions_m, tets);
  CheckAllNodesUsed(static_cast<int>(rest_positions_m.size()), tets);

  TetMesh mesh;
  mesh.rest_positions_ = std::move(rest_positions_m);
  mesh.tets_ = std::move(tets);
  const int num_nodes = mesh.num_nodes();
  const int num_tets = mesh.num_tets();

  // Faces: pair up the faces of neighbouring tets; unpaired faces form the surface.
  std::vector<FaceRecord> faces;
  faces.reserve(4 * num_tets);
  for (int t = 0; t < num_tets; ++t) {
    for (int k = 0; k < 4; ++k) {
      std::array<int32_t, 3> key = {mesh.tets_[t][kFaceOpposite[k][0]],
                                    mesh.tets_[t][kFaceOpposite[k][1]],
                                    mesh.tets_[t][kFaceOpposite[k][2]]};
      std::sort(key.begin(), key.end());
      faces.push_back({key, t, k});
    }
  }
  std::sort(faces.begin(), faces.end(), [](const FaceRecord& a, const FaceRecord& b) {
    return a.key != b.key ? a.key < b.key : a.tet < b.tet;
  });
  mesh.tet_neighbors_.assign(num_tets, {-1, -1, -1, -1});
  for (size_t i = 0; i < faces.size();) {
    size_t j = i;
    while (j < faces.size() && faces[j].key == faces[i].key) ++j;
    const FaceRecord& f = faces[i];
    if (j - i == 1) {
      const Tet& e = mesh.tets_[f.tet];
      mesh.surface_.push_back({e[kFaceOpposite[f.local][0]], e[kFaceOpposite[f.local][1]],
                               e[kFaceOpposite[f.local][2]]});
    } else if (j - i == 2) {
      mesh.tet_neighbors_[f.tet][f.local] = faces[i + 1].tet;
      mesh.tet_neighbors_[faces[i + 1].tet][faces[i + 1].local] = f.tet;
    } else {
      throw MeshError("face (" + std::to_string(f.key[0]) + ", " + std::to_string(f.key[1]) + ", " +
                          std::to_string(f.key[2]) + ") is shared by " + std::to_string(j - i) +
                          " tets (at most 2 allowed)",
                      faces[i + 2].tet);
    }
    i = j;
  }

  // Node -> tets and node -> neighbouring nodes.
  std::vector<std::vector<int32_t>> node_tets(num_nodes), node_neighbors(num_nodes);
  for (int t = 0; t < num_tets; ++t) {
    for (int a : mesh.tets_[t]) {
      node_tets[a].push_back(t);
      for (int b : mesh.tets_[t]) node_neighbors[a].push_back(b);
    }
  }
  for (auto& l : node_neighbors) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  BuildCsr(num_nodes, node_tets, &mesh.node_tet_offsets_, &mesh.node_tet_indices_);
  BuildCsr(num_nodes, node_neighbors, &mesh.node_neighbor_offsets_, &mesh.node_neighbor_indices_);

  mesh.bounds_min_ = mesh.bounds_max_ = mesh.rest_positions_[0];
  for (const Vec3& p : mesh.rest_positions_) {
    mesh.bounds_min_ = mesh.bounds_min_.cwiseMin(p);
    mesh.bounds_max_ = mesh.bounds_max_.cwiseMax(p);
  }

  if (warnings) {
    WarnIfNonManifold(mesh.surface_, warnings);
    const int parts = CountConnectedParts(mesh.tet_neighbors_);
    if (parts > 1) {
      warnings->push_back("mesh has " + std::to_string(parts) +
                          " parts not connected through faces");
    }
  }
  return mesh;
}

double TetMesh::rest_volume(int t) const {
  const Tet& e = tets_[t];
  const auto& x = rest_positions_;
  return SignedTetVolume(x[e[0]], x[e[1]], x[e[2]], x[e[3]]);
}

double TetMesh::total_rest_volume() const {
  double sum = 0.0;
  for (int t = 0; t < num_tets(); ++t) sum += rest_volume(t);
  return sum;
}

}  // namespace hapfem
