#include "server/frame_layout.h"

#include <limits>

namespace hapfem::server {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

void AppendRest(const Vec3& p, std::vector<float>* out) {
  for (int k = 0; k < 3; ++k) out->push_back(static_cast<float>(p[k]));
}

// The FEM surface: its vertices' nodes and its triangles in vertex indices; *vertex_of_node
// maps each node to its frame vertex (kNone for the interior).
void PlanSurface(const TetMesh& mesh, FrameLayoutPlan* plan,
                 std::vector<uint32_t>* vertex_of_node) {
  plan->frame_nodes = SurfaceNodes(mesh);
  vertex_of_node->assign(mesh.num_nodes(), kNone);
  for (size_t v = 0; v < plan->frame_nodes.size(); ++v)
    (*vertex_of_node)[plan->frame_nodes[v]] = static_cast<uint32_t>(v);
  for (const Triangle& t : mesh.surface())
    for (int n : t) plan->triangles.push_back((*vertex_of_node)[n]);
}

void AppendVisualAttributes(const mesher::VisualSurface& s, FrameLayoutPlan* plan) {
  for (const Vec3& n : s.normals)
    for (int k = 0; k < 3; ++k) plan->visual_normals.push_back(static_cast<float>(n[k]));
  for (const Eigen::Vector2d& uv : s.tex_coords)
    for (int k = 0; k < 2; ++k) plan->visual_tex_coords.push_back(static_cast<float>(uv[k]));
}

}  // namespace

uint32_t FrameLayoutPlan::visual_triangle_count() const {
  switch (layout) {
    case wire::FrameLayout::Surface:
      return 0;
    case wire::FrameLayout::BoundNodes:
      return static_cast<uint32_t>(visual_triangles.size() / 3);
    case wire::FrameLayout::VisualVertices:
      return static_cast<uint32_t>(triangles.size() / 3);  // the visual surface's own
  }
  return 0;
}

protocol::MeshPartData FrameLayoutPlan::Part(wire::MeshPart part) const {
  switch (part) {
    case wire::MeshPart::RestPositions:
      return {.positions = rest_positions_m};
    case wire::MeshPart::Triangles:
      return {.indices = triangles};
    case wire::MeshPart::VisualTriangles:
      return {.indices = visual_triangles};
    case wire::MeshPart::VisualBinding:
      return {.indices = binding_indices, .values = binding_weights};
    case wire::MeshPart::VisualNormals:
      return {.values = visual_normals};
    case wire::MeshPart::VisualTexCoords:
      return {.values = visual_tex_coords};
  }
  return {};
}

FrameLayoutPlan PlanFrames(const TetMesh& mesh, const std::optional<io::EmbeddedVisual>& visual) {
  FrameLayoutPlan plan;
  std::vector<uint32_t> vertex_of_node;
  PlanSurface(mesh, &plan, &vertex_of_node);
  if (visual) {
    // The interior nodes of the bound tets become frame vertices after the surface's.
    for (const mesher::TetBinding& b : visual->embedding.bindings) {
      for (int n : mesh.tets()[b.tet]) {
        if (vertex_of_node[n] != kNone) continue;
        vertex_of_node[n] = static_cast<uint32_t>(plan.frame_nodes.size());
        plan.frame_nodes.push_back(n);
      }
    }
    const mesher::VisualSurface& s = visual->surface;
    AppendVisualAttributes(s, &plan);
    if (s.positions_m.size() < plan.frame_nodes.size()) {
      // Fewer visual vertices than bound nodes: the frames carry the visual surface itself.
      plan.layout = wire::FrameLayout::VisualVertices;
      plan.frame_nodes.clear();
      plan.triangles.clear();
      for (const mesher::TetBinding& b : visual->embedding.bindings) {
        FrameStencil st;
        for (int k = 0; k < 4; ++k) {
          st.nodes[k] = mesh.tets()[b.tet][k];
          st.weights[k] = static_cast<float>(b.weights[k]);
        }
        plan.stencils.push_back(st);
      }
      for (const Vec3& p : s.positions_m) AppendRest(p, &plan.rest_positions_m);
      for (const Triangle& t : s.triangles)
        for (int v : t) plan.triangles.push_back(static_cast<uint32_t>(v));
      return plan;
    }
    plan.layout = wire::FrameLayout::BoundNodes;
    for (const mesher::TetBinding& b : visual->embedding.bindings) {
      for (int k = 0; k < 4; ++k) {
        plan.binding_indices.push_back(vertex_of_node[mesh.tets()[b.tet][k]]);
        plan.binding_weights.push_back(static_cast<float>(b.weights[k]));
      }
    }
    for (const Triangle& t : s.triangles)
      for (int v : t) plan.visual_triangles.push_back(static_cast<uint32_t>(v));
  }
  for (int n : plan.frame_nodes) AppendRest(mesh.rest_positions()[n], &plan.rest_positions_m);
  return plan;
}

}  // namespace hapfem::server
