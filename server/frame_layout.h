#pragma once
// What the frames' vertices are (docs/PROTOCOL.md section 6, "The visual surface"), chosen once
// per scene: the FEM surface's vertices alone (no visual surface); those and the interior nodes
// a visual surface is bound to, the client applying the binding (BoundNodes); or the visual
// surface's own vertices, the server applying it (VisualVertices) - whichever sends fewer
// vertices per frame. Plain data, built off the real-time threads.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "protocol/chunking.h"
#include "solver/io/scene.h"
#include "solver/tet_mesh.h"

namespace hapfem::server {

/// A frame vertex of the VisualVertices layout: sum_k weights[k] x(nodes[k]).
struct FrameStencil {
  std::array<int32_t, 4> nodes;
  std::array<float, 4> weights;
};

struct FrameLayoutPlan {
  wire::FrameLayout layout = wire::FrameLayout::Surface;
  std::vector<int> frame_nodes;         // Surface, BoundNodes: the node of each frame vertex
  std::vector<FrameStencil> stencils;   // VisualVertices: each frame vertex
  std::vector<float> rest_positions_m;  // each frame vertex at rest, 3 floats (RestPositions)
  std::vector<uint32_t> triangles;      // the Triangles part, in frame vertices
  // The visual parts: VisualTriangles and VisualBinding (BoundNodes only), VisualNormals,
  // VisualTexCoords (empty when the file has none).
  std::vector<uint32_t> visual_triangles, binding_indices;
  std::vector<float> binding_weights, visual_normals, visual_tex_coords;

  size_t frame_vertex_count() const { return rest_positions_m.size() / 3; }
  /// 0 without a visual surface (every visual vertex has a normal).
  uint32_t visual_vertex_count() const { return static_cast<uint32_t>(visual_normals.size() / 3); }
  uint32_t visual_triangle_count() const;
  /// The part as chunks carry it; empty for a part this layout does not have.
  protocol::MeshPartData Part(wire::MeshPart part) const;
};

/// @param visual the scene's visual surface, if it has one.
FrameLayoutPlan PlanFrames(const TetMesh& mesh, const std::optional<io::EmbeddedVisual>& visual);

}  // namespace hapfem::server
