// The visual surface rebuilt on the client (clients/visual_surface.h): the binding applied to a
// frame, the artist's normals turned with the surface, and inconsistent parts refused.
#include "clients/visual_surface.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace hapfem::client {
namespace {

using V3 = Eigen::Vector3f;

// Frame vertices: a tetrahedron's corners and one more point. The visual surface: a square of
// four vertices bound inside the tetrahedron, two triangles, normals tilted from the square's
// (an artist's, not the geometry's).
SurfaceMesh BoundSquare() {
  SurfaceMesh m;
  m.frame_layout = wire::FrameLayout::BoundNodes;
  m.rest_positions_m = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 5, 5, 5};
  m.triangles = {0, 2, 1};
  const float w[4][4] = {{0.7f, 0.1f, 0.1f, 0.1f},
                         {0.1f, 0.5f, 0.1f, 0.3f},
                         {0.1f, 0.4f, 0.4f, 0.1f},
                         {0.3f, 0.1f, 0.5f, 0.1f}};
  for (const auto& row : w)
    for (int k = 0; k < 4; ++k) {
      m.binding_indices.push_back(static_cast<uint32_t>(k));
      m.binding_weights.push_back(row[k]);
    }
  m.visual_triangles = {0, 1, 2, 0, 2, 3};
  const V3 tilted = V3(0.3f, 0.2f, 1.0f).normalized();
  for (int v = 0; v < 4; ++v)
    for (int k = 0; k < 3; ++k) m.visual_normals.push_back(tilted[k]);
  m.visual_tex_coords = {0, 0, 1, 0, 1, 1, 0, 1};
  return m;
}

V3 At(std::span<const float> a, size_t v) { return {a[3 * v], a[3 * v + 1], a[3 * v + 2]}; }

TEST(VisualSurfaceTest, ARigidMotionMovesAndTurnsTheVisualSurfaceWithIt) {
  const SurfaceMesh mesh = BoundSquare();
  std::optional<VisualSurface> s = VisualSurface::FromMesh(mesh);
  ASSERT_TRUE(s);
  ASSERT_EQ(s->vertex_count(), 4u);
  EXPECT_EQ(s->tex_coords().size(), 8u);
  const std::vector<V3> rest = {At(s->positions_m(), 0), At(s->positions_m(), 1),
                                At(s->positions_m(), 2), At(s->positions_m(), 3)};
  EXPECT_LT((rest[0] - V3(0.1f, 0.1f, 0.1f)).norm(), 1e-6f);  // the binding at rest
  const Eigen::Matrix3f r = Eigen::AngleAxisf(1.2f, V3(1, 2, -1).normalized()).toRotationMatrix();
  const V3 shift(0.3f, -0.1f, 2.0f);
  std::vector<float> frame(mesh.rest_positions_m.size());
  for (size_t v = 0; v < frame.size() / 3; ++v) {
    const V3 x = r * At(mesh.rest_positions_m, v) + shift;
    for (int k = 0; k < 3; ++k) frame[3 * v + k] = x[k];
  }
  ASSERT_TRUE(s->Update(frame));
  const V3 tilted = V3(0.3f, 0.2f, 1.0f).normalized();
  for (size_t v = 0; v < 4; ++v) {
    EXPECT_LT((At(s->positions_m(), v) - (r * rest[v] + shift)).norm(), 1e-5f) << v;
    EXPECT_LT((At(s->normals(), v) - r * tilted).norm(), 1e-5f) << v;
  }
  // A shear: each normal goes as normals do, A^-T n (the surface stays perpendicular to it).
  Eigen::Matrix3f a;
  a << 1.0f, 0.6f, 0.0f, 0.0f, 1.2f, 0.0f, 0.3f, 0.0f, 0.8f;
  for (size_t v = 0; v < frame.size() / 3; ++v) {
    const V3 x = a * At(mesh.rest_positions_m, v);
    for (int k = 0; k < 3; ++k) frame[3 * v + k] = x[k];
  }
  ASSERT_TRUE(s->Update(frame));
  const V3 sheared = (a.inverse().transpose() * tilted).normalized();
  for (size_t v = 0; v < 4; ++v) EXPECT_LT((At(s->normals(), v) - sheared).norm(), 1e-5f) << v;
  // Back at rest, the artist's normals again.
  ASSERT_TRUE(s->Update(mesh.rest_positions_m));
  for (size_t v = 0; v < 4; ++v) EXPECT_LT((At(s->normals(), v) - tilted).norm(), 1e-6f) << v;
  // A frame of another size (another mesh) is not applied.
  EXPECT_FALSE(s->Update(std::span<const float>(frame).first(9)));
}

TEST(VisualSurfaceTest, TheVisualVerticesLayoutDrawsTheFrameItself) {
  SurfaceMesh m;
  m.frame_layout = wire::FrameLayout::VisualVertices;
  m.rest_positions_m = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  m.triangles = {0, 1, 2};
  m.visual_normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  std::optional<VisualSurface> s = VisualSurface::FromMesh(m);
  ASSERT_TRUE(s);
  const std::vector<float> frame = {0, 0, 0, 1, 0, 0, 0, 0, 1};  // turned 90 degrees about x
  ASSERT_TRUE(s->Update(frame));
  EXPECT_TRUE(std::equal(frame.begin(), frame.end(), s->positions_m().begin()));
  EXPECT_LT((At(s->normals(), 0) - V3(0, -1, 0)).norm(), 1e-6f);
  EXPECT_EQ(std::vector<uint32_t>(s->triangles().begin(), s->triangles().end()), m.triangles);
}

TEST(VisualSurfaceTest, PartsThatDisagreeAreRefusedWithWhy) {
  EXPECT_FALSE(VisualSurface::FromMesh(SurfaceMesh{}));  // no visual surface
  std::string error;
  SurfaceMesh past = BoundSquare();
  past.binding_indices[5] = 5;  // the frame has vertices 0..4
  EXPECT_FALSE(VisualSurface::FromMesh(past, &error));
  EXPECT_EQ(error, "the binding names frame vertex 5 of 5");
  SurfaceMesh triangle = BoundSquare();
  triangle.visual_triangles[4] = 4;
  EXPECT_FALSE(VisualSurface::FromMesh(triangle, &error));
  EXPECT_EQ(error, "a visual triangle names vertex 4 of 4");
  SurfaceMesh normals = BoundSquare();
  normals.visual_normals.pop_back();
  EXPECT_FALSE(VisualSurface::FromMesh(normals, &error));
  EXPECT_EQ(error, "the normals are not 3 per vertex");
  SurfaceMesh weights = BoundSquare();
  weights.binding_weights.pop_back();
  EXPECT_FALSE(VisualSurface::FromMesh(weights, &error));
  EXPECT_EQ(error, "the binding has 15 weights for 4 vertices");
}

}  // namespace
}  // namespace hapfem::client
