// What the frames carry (server/frame_layout.h): the FEM surface alone; with a visual surface,
// the surface and the nodes it is bound to, or the visual vertices themselves, whichever is
// fewer; and the binding puts the visual surface where it is at rest.
#include "server/frame_layout.h"

#include <gtest/gtest.h>

#include "solver/box_mesh.h"

namespace hapfem::server {
namespace {

// The box mesh's defaults: 0.4 x 0.1 x 0.1 m from the origin, 8 x 2 x 2 cells of five tets.
TetMesh Box() { return GenerateBoxMesh(BoxMeshSpec{}); }

// A visual surface of n x n points on the box's top face, 1 mm above it (outside the tets),
// and triangles between them; normals up.
io::EmbeddedVisual TopSheet(const TetMesh& mesh, int n) {
  io::EmbeddedVisual v;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      v.surface.positions_m.push_back(Vec3(0.4 * i / (n - 1), 0.1 * j / (n - 1), 0.101));
      v.surface.normals.push_back(Vec3::UnitZ());
      v.surface.tex_coords.emplace_back(double(i) / (n - 1), double(j) / (n - 1));
    }
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j;
      v.surface.triangles.push_back({a, a + n, a + n + 1});
      v.surface.triangles.push_back({a, a + n + 1, a + 1});
    }
  v.embedding = mesher::EmbedPoints(mesh, v.surface.positions_m);
  return v;
}

Vec3 RestOf(const FrameLayoutPlan& plan, size_t v) {
  return Vec3(plan.rest_positions_m[3 * v], plan.rest_positions_m[3 * v + 1],
              plan.rest_positions_m[3 * v + 2]);
}

TEST(FrameLayoutTest, WithoutAVisualSurfaceTheFramesAreTheFemSurface) {
  const TetMesh mesh = Box();
  const FrameLayoutPlan plan = PlanFrames(mesh, std::nullopt);
  EXPECT_EQ(plan.layout, wire::FrameLayout::Surface);
  EXPECT_EQ(plan.frame_nodes, SurfaceNodes(mesh));
  EXPECT_EQ(plan.triangles.size(), 3 * mesh.surface().size());
  EXPECT_EQ(plan.visual_vertex_count(), 0u);
  for (int p = 2; p < protocol::kMeshPartCount; ++p)
    EXPECT_EQ(protocol::ElementCount(static_cast<wire::MeshPart>(p),
                                     plan.Part(static_cast<wire::MeshPart>(p))),
              0);
}

TEST(FrameLayoutTest, AFineVisualSurfaceTravelsAsTheNodesItIsBoundTo) {
  const TetMesh mesh = Box();
  const io::EmbeddedVisual visual = TopSheet(mesh, 30);  // 900 vertices, more than the nodes
  const FrameLayoutPlan plan = PlanFrames(mesh, visual);
  ASSERT_EQ(plan.layout, wire::FrameLayout::BoundNodes);
  // The FEM surface first, as without a visual surface (old clients draw it unchanged).
  const std::vector<int> surface = SurfaceNodes(mesh);
  ASSERT_GE(plan.frame_nodes.size(), surface.size());
  EXPECT_TRUE(std::equal(surface.begin(), surface.end(), plan.frame_nodes.begin()));
  EXPECT_LT(plan.frame_vertex_count(), 900u);
  EXPECT_EQ(plan.visual_vertex_count(), 900u);
  EXPECT_EQ(plan.visual_triangle_count(), 2u * 29 * 29);
  ASSERT_EQ(plan.binding_indices.size(), 4u * 900);
  // The binding applied to the frame's rest positions is the visual surface at rest.
  for (size_t v = 0; v < 900; ++v) {
    Vec3 x = Vec3::Zero();
    for (int k = 0; k < 4; ++k) {
      ASSERT_LT(plan.binding_indices[4 * v + k], plan.frame_vertex_count());
      x += plan.binding_weights[4 * v + k] * RestOf(plan, plan.binding_indices[4 * v + k]);
    }
    EXPECT_LT((x - visual.surface.positions_m[v]).norm(), 1e-6) << v;
  }
  EXPECT_EQ(protocol::ElementCount(wire::MeshPart::VisualBinding,
                                   plan.Part(wire::MeshPart::VisualBinding)),
            900);
  EXPECT_EQ(protocol::ElementCount(wire::MeshPart::VisualTexCoords,
                                   plan.Part(wire::MeshPart::VisualTexCoords)),
            900);
}

TEST(FrameLayoutTest, ACoarseVisualSurfaceTravelsAsItsOwnVertices) {
  const TetMesh mesh = Box();
  const io::EmbeddedVisual visual = TopSheet(mesh, 4);  // 16 vertices, fewer than the nodes
  const FrameLayoutPlan plan = PlanFrames(mesh, visual);
  ASSERT_EQ(plan.layout, wire::FrameLayout::VisualVertices);
  EXPECT_TRUE(plan.frame_nodes.empty());
  ASSERT_EQ(plan.stencils.size(), 16u);
  EXPECT_EQ(plan.frame_vertex_count(), 16u);
  EXPECT_EQ(plan.triangles.size(), 3u * 18);  // the visual triangles are the Triangles part
  EXPECT_TRUE(plan.visual_triangles.empty());
  EXPECT_TRUE(plan.binding_indices.empty());
  for (size_t v = 0; v < 16; ++v) {
    EXPECT_LT((RestOf(plan, v) - visual.surface.positions_m[v]).norm(), 1e-6) << v;
    Vec3 x = Vec3::Zero();  // the stencil puts it there too
    for (int k = 0; k < 4; ++k)
      x += plan.stencils[v].weights[k] * mesh.rest_positions()[plan.stencils[v].nodes[k]];
    EXPECT_LT((x - visual.surface.positions_m[v]).norm(), 1e-6) << v;
  }
}

}  // namespace
}  // namespace hapfem::server
