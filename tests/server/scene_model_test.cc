#include "server/scene_model.h"

#include <gtest/gtest.h>

#include "server/scene_runtime.h"
#include "test_scene.h"

namespace hapfem::server {
namespace {

TEST(SceneModelTest, TheSurfaceViewersAreSentIsTheMeshesBoundaryAtRest) {
  const std::unique_ptr<SceneRuntime> runtime = testing::SmallBeam(5);
  const SceneModel& m = runtime->model();
  const TetMesh& mesh = m.fem().mesh();
  const protocol::ObjectSummary& s = m.summary();
  EXPECT_EQ(s.mesh_version, 5u);
  EXPECT_EQ(s.tet_count, mesh.num_tets());
  const FrameLayoutPlan& f = m.frames();
  EXPECT_EQ(s.frame_layout, wire::FrameLayout::Surface);
  EXPECT_EQ(s.visual_vertex_count, 0u);
  ASSERT_EQ(s.vertex_count, f.frame_nodes.size());
  ASSERT_EQ(s.vertex_count, SurfaceNodes(mesh).size());
  ASSERT_EQ(f.rest_positions_m.size(), 3u * s.vertex_count);
  ASSERT_EQ(f.triangles.size(), 3u * s.triangle_count);
  for (size_t v = 0; v < f.frame_nodes.size(); ++v) {
    const Vec3& p = mesh.rest_positions()[f.frame_nodes[v]];
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(f.rest_positions_m[3 * v + k], static_cast<float>(p[k])) << v;
  }
  for (uint32_t index : f.triangles) EXPECT_LT(index, s.vertex_count);
  // The group count is the solver's, fixed when it was built.
  EXPECT_EQ(m.num_groups(), runtime->solver().num_groups());
  EXPECT_NE(m.description().find(std::to_string(mesh.num_tets()) + " tets"), std::string::npos);
}

}  // namespace
}  // namespace hapfem::server
