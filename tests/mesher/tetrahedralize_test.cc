// Filling surfaces with tetrahedra (mesher/tetrahedralize.h): the tets fill the surface, meet
// a tet count or an edge length, and round-trip through Gmsh 4.1 into a mesh the scene reads.
#include "mesher/tetrahedralize.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "solver/io/input_error.h"
#include "solver/io/mesh_file.h"
#include "solver/tet_mesh.h"
#include "temp_file.h"
#include "test_surfaces.h"

namespace hapfem::mesher {
namespace {

using ::testing::HasSubstr;

double Volume(const TetrahedralMesh& m) {
  double v = 0;
  for (const Tet& t : m.tets) {
    const auto& x = m.positions_m;
    v += SignedTetVolume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]);
  }
  return v;
}

TEST(TetrahedralizeTest, KeepingTheSurfaceFillsExactlyItsVolume) {
  const SurfaceMesh sphere = testing::Icosphere(0.05, 2);
  const SurfaceSummary checked = CheckSurface(sphere, "sphere");
  const TetrahedralMesh m = Tetrahedralize(sphere, checked, {}, "sphere");
  EXPECT_EQ(m.edge_m, 0.0);
  EXPECT_NEAR(Volume(m), checked.volume_m3, 1e-9 * checked.volume_m3);
  // A mesh the solver takes, whose surface is the sphere's 320 triangles.
  const TetMesh mesh = TetMesh::Build(m.positions_m, m.tets);
  EXPECT_EQ(mesh.surface().size(), sphere.triangles.size());
}

TEST(TetrahedralizeTest, MeetsATetCountWithinTenPercent) {
  const SurfaceMesh sphere = testing::Icosphere(0.05, 3);
  const SurfaceSummary checked = CheckSurface(sphere, "sphere");
  const TetrahedralMesh m = Tetrahedralize(sphere, checked, {.tets = 3000}, "sphere");
  EXPECT_NEAR(static_cast<double>(m.tets.size()), 3000.0, 300.0);
  EXPECT_GT(m.edge_m, 0.0);
  // Remeshed, the surface is the sphere's again to within its faceting.
  EXPECT_NEAR(Volume(m), checked.volume_m3, 0.03 * checked.volume_m3);
  TetMesh::Build(m.positions_m, m.tets);
}

TEST(TetrahedralizeTest, MeetsAnEdgeLength) {
  const SurfaceMesh sphere = testing::Icosphere(0.05, 3);
  const TetrahedralMesh m =
      Tetrahedralize(sphere, CheckSurface(sphere, "sphere"), {.edge_m = 0.01}, "sphere");
  double sum = 0;
  int edges = 0;
  for (const Tet& t : m.tets) {
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b, ++edges)
        sum += (m.positions_m[t[a]] - m.positions_m[t[b]]).norm();
  }
  // Gmsh sizes edges near the target; its optimiser spreads them by some tens of per cent.
  EXPECT_NEAR(sum / edges, 0.01, 0.003);
}

TEST(TetrahedralizeTest, EveryShellIsASolid) {
  const SurfaceMesh two =
      testing::Joined(testing::Icosphere(0.05, 2), testing::Icosphere(0.02, 2, Vec3(0.2, 0, 0)));
  const SurfaceSummary checked = CheckSurface(two, "two");
  const TetrahedralMesh m = Tetrahedralize(two, checked, {}, "two");
  EXPECT_NEAR(Volume(m), checked.volume_m3, 1e-9 * checked.volume_m3);
  std::vector<std::string> warnings;
  TetMesh::Build(m.positions_m, m.tets, &warnings);
  EXPECT_THAT(warnings, ::testing::Contains("mesh has 2 parts not connected through faces"));
}

TEST(TetrahedralizeTest, WritesGmsh41ThatTheSceneReads) {
  const hapfem::testing::TempDir dir;
  const SurfaceMesh sphere = testing::Icosphere(0.05, 2);
  const TetrahedralMesh m = Tetrahedralize(sphere, CheckSurface(sphere, "s"), {}, "s");
  WriteGmsh41(m, dir.path() / "sphere.msh");
  const TetMesh read = io::ReadMeshFile(dir.path() / "sphere.msh");
  ASSERT_EQ(read.num_nodes(), static_cast<int>(m.positions_m.size()));
  ASSERT_EQ(read.num_tets(), static_cast<int>(m.tets.size()));
  for (size_t i = 0; i < m.positions_m.size(); ++i)
    EXPECT_LT((read.rest_positions()[i] - m.positions_m[i]).norm(), 1e-15);
  EXPECT_EQ(read.tets(), m.tets);
}

TEST(TetrahedralizeTest, RefusesHugeTargets) {
  const SurfaceMesh sphere = testing::Icosphere(0.05, 1);
  const SurfaceSummary checked = CheckSurface(sphere, "s.stl");
  const auto error = [&](const TetSizing& sizing) {
    try {
      Tetrahedralize(sphere, checked, sizing, "s.stl");
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error({.tets = kMaxTets + 1}),
            "s.stl: asked for about 2000001 tets, more than the 2000000 hapfem-mesh makes; give "
            "a larger edge or fewer tets");
  EXPECT_THAT(error({.edge_m = 1e-5}), HasSubstr("s.stl: that edge length would make about "));
  EXPECT_THAT(error({.edge_m = -1}), HasSubstr("the edge length must be a positive number"));
}

}  // namespace
}  // namespace hapfem::mesher
