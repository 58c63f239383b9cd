#pragma once
// Tetrahedral mesh: rest positions, tetrahedra, boundary surface and adjacency.
// Immutable once built; built only through TetMesh::Build, which validates it.

#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/types.h"

namespace hapfem {

/// A mesh that cannot be simulated. `tet()` / `node()` name the offending element or node
/// (-1 when the problem is not local) so that file readers can point at the source line.
class MeshError : public std::invalid_argument {
 public:
  MeshError(const std::string& what, int tet = -1, int node = -1)
      : std::invalid_argument(what), tet_(tet), node_(node) {}
  int tet() const { return tet_; }
  int node() const { return node_; }

 private:
  int tet_;
  int node_;
};

class TetMesh {
 public:
  /// Validates and builds a mesh.
  /// @param rest_positions_m node positions at rest, m.
  /// @param tets tetrahedra, positively oriented (see Tet).
  /// @param warnings if not null, receives problems that do not prevent simulation
  ///        (non-manifold surface, disconnected parts).
  /// @throws MeshError for an empty mesh, non-finite positions, out-of-range or repeated
  ///         indices, degenerate or inverted tets, unused nodes, or a face shared by more than
  ///         two tets.
  static TetMesh Build(std::vector<Vec3> rest_positions_m, std::vector<Tet> tets,
                       std::vector<std::string>* warnings = nullptr);

  int num_nodes() const { return static_cast<int>(rest_positions_.size()); }
  int num_tets() const { return static_cast<int>(tets_.size()); }
  const std::vector<Vec3>& rest_positions() const { return rest_positions_; }
  const std::vector<Tet>& tets() const { return tets_; }

  /// Boundary triangles (faces of exactly one tet), counter-clockwise seen from outside.
  const std::vector<Triangle>& surface() const { return surface_; }

  /// Tets that use node i.
  std::span<const int32_t> node_tets(int i) const {
    return Row(node_tet_offsets_, node_tet_indices_, i);
  }
  /// Nodes that share a tet with node i, including i itself, ascending.
  std::span<const int32_t> node_neighbors(int i) const {
    return Row(node_neighbor_offsets_, node_neighbor_indices_, i);
  }
  /// Tet across the face opposite local vertex k of tet t, or -1 on the boundary.
  int tet_neighbor(int t, int k) const { return tet_neighbors_[t][k]; }

  /// Signed rest volume of tet t, m^3 (positive for every tet of a built mesh).
  double rest_volume(int t) const;
  /// Sum of rest volumes, m^3.
  double total_rest_volume() const;
  /// Axis-aligned bounds of the rest positions, m.
  Vec3 bounds_min() const { return bounds_min_; }
  Vec3 bounds_max() const { return bounds_max_; }

 private:
  TetMesh() = default;
  static std::span<const int32_t> Row(const std::vector<int32_t>& offsets,
                                      const std::vector<int32_t>& indices, int i) {
    return {indices.data() + offsets[i], static_cast<size_t>(offsets[i + 1] - offsets[i])};
  }

  std::vector<Vec3> rest_positions_;
  std::vector<Tet> tets_;
  std::vector<Triangle> surface_;
  std::vector<int32_t> node_tet_offsets_, node_tet_indices_;
  std::vector<int32_t> node_neighbor_offsets_, node_neighbor_indices_;
  std::vector<std::array<int32_t, 4>> tet_neighbors_;
  Vec3 bounds_min_ = Vec3::Zero();
  Vec3 bounds_max_ = Vec3::Zero();
};

/// The nodes of the mesh's boundary triangles, ascending, each once.
std::vector<int> SurfaceNodes(const TetMesh& mesh);

/// Signed volume of the tetrahedron (a, b, c, d), m^3.
double SignedTetVolume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// If every tet is negatively oriented (a file written with the opposite vertex-order
/// convention), swaps two vertices of each so that all are positive, and returns true.
/// Leaves a mesh with mixed or positive orientation untouched (Build reports inverted tets).
bool OrientIfUniformlyNegative(const std::vector<Vec3>& positions_m, std::vector<Tet>* tets);

}  // namespace hapfem
