#pragma once
// The deformed visual surface, rebuilt from the vertex frames (docs/PROTOCOL.md section 6, "The
// visual surface"): a visual vertex is the weighted sum of four frame vertices, the corners of
// its tet (FrameLayout BoundNodes), or a frame vertex itself (VisualVertices). Its normal is its
// rest normal (the artist's, so hard edges and smoothing stay as drawn) carried by the
// deformation: with BoundNodes by the tet's deformation gradient F as normals transform,
// n ~ cof(F) n_rest (exact for any motion the tet undergoes); with VisualVertices, where the
// client knows no tet, turned by the shortest rotation that takes the surface's own normal there
// at rest (area-weighted over its triangles) to the deformed one.
//
//   std::optional<VisualSurface> visual = VisualSurface::FromMesh(*client.mesh());
//   client.CopyFrame(&frame);                // every frame
//   visual->Update(frame);                   // then positions_m(), normals() to the renderer

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "clients/connection.h"

namespace hapfem::client {

/// Every vertex's unit normal, the area-weighted sum of its triangles' (zero where it has none),
/// 3 floats per vertex into `normals` (as many as `positions_m`). Allocates nothing.
void VertexNormals(std::span<const float> positions_m, std::span<const uint32_t> triangles,
                   std::span<float> normals);

class VisualSurface {
 public:
  /// Nothing when the mesh has no visual surface; *error (if given) says what is inconsistent
  /// when its parts disagree (an index past its part, a size that does not match).
  static std::optional<VisualSurface> FromMesh(const SurfaceMesh& mesh,
                                               std::string* error = nullptr);

  /// Any thread that owns this object; allocates nothing. @param frame_positions_m 3 floats per
  /// frame vertex (Client::CopyFrame); a frame of another size is ignored (returns false).
  bool Update(std::span<const float> frame_positions_m);

  size_t vertex_count() const { return positions_.size() / 3; }
  std::span<const float> positions_m() const { return positions_; }  // 3 per vertex, m
  std::span<const float> normals() const { return normals_; }        // 3 per vertex, unit
  std::span<const float> tex_coords() const { return tex_coords_; }  // 2 per vertex, or empty
  std::span<const uint32_t> triangles() const { return triangles_; }

 private:
  VisualSurface() = default;
  void Place(std::span<const float> frame_positions_m);         // positions_
  void CarryNormals(std::span<const float> frame_positions_m);  // BoundNodes
  void TurnNormals();                                           // VisualVertices

  bool bound_ = false;       // BoundNodes: apply the binding
  size_t frame_floats_ = 0;  // 3 per frame vertex
  std::vector<uint32_t> binding_indices_;
  std::vector<float> binding_weights_;
  std::vector<Eigen::Matrix3f> rest_edges_inverse_;  // BoundNodes: of each vertex's tet
  std::vector<uint32_t> triangles_;
  std::vector<float> rest_normals_, rest_face_normals_, tex_coords_;
  std::vector<float> positions_, normals_, face_normals_;
};

}  // namespace hapfem::client
