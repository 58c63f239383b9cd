#include "solver/tet_mesh.h"

#include <algorithm>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "solver/box_mesh.h"

namespace hapfem {
namespace {

using ::testing::HasSubstr;

// Two tets sharing the face (1, 2, 3).
std::vector<Vec3> TwoTetPositions() {
  return {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1)};
}
std::vector<Tet> TwoTets() { return {{0, 1, 2, 3}, {1, 4, 2, 3}}; }

std::string BuildError(std::vector<Vec3> x, std::vector<Tet> tets) {
  try {
    TetMesh::Build(std::move(x), std::move(tets));
  } catch (const MeshError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TetMeshTest, TwoTetsShareOneFace) {
  const TetMesh mesh = TetMesh::Build(TwoTetPositions(), TwoTets());
  EXPECT_EQ(mesh.surface().size(), 6u);
  EXPECT_EQ(mesh.tet_neighbor(0, 0), 1);  // face opposite node 0 is (1, 2, 3)
  EXPECT_EQ(mesh.tet_neighbor(1, 1), 0);  // face opposite node 4
  EXPECT_EQ(mesh.tet_neighbor(0, 1), -1);
  EXPECT_THAT(std::vector<int>(mesh.node_neighbors(0).begin(), mesh.node_neighbors(0).end()),
              ::testing::ElementsAre(0, 1, 2, 3));
  EXPECT_EQ(mesh.node_tets(2).size(), 2u);
}

TEST(TetMeshTest, SurfaceIsClosedAndOutward) {
  const Vec3 size(0.4, 0.1, 0.2);
  const TetMesh mesh = GenerateBoxMesh({{4, 2, 3}, size, Vec3::Zero(), 6});
  const Vec3 centre = 0.5 * size;
  // Divergence theorem: V = 1/3 sum over the surface of (x . n) A.
  double volume = 0.0;
  for (const Triangle& tri : mesh.surface()) {
    const Vec3& a = mesh.rest_positions()[tri[0]];
    const Vec3& b = mesh.rest_positions()[tri[1]];
    const Vec3& c = mesh.rest_positions()[tri[2]];
    const Vec3 area_normal = 0.5 * (b - a).cross(c - a);
    const Vec3 centroid = (a + b + c) / 3.0;
    volume += centroid.dot(area_normal) / 3.0;
    EXPECT_GT(area_normal.dot(centroid - centre), 0) << "triangle faces inward";
  }
  EXPECT_NEAR(volume, size.prod(), 1e-14);
}

TEST(TetMeshTest, SurfaceNodesAreTheBoundaryNodesOnce) {
  // 3 x 3 x 3 cells: 4^3 = 64 nodes, of which the 2^3 = 8 inside touch no boundary face.
  const TetMesh mesh = GenerateBoxMesh({{3, 3, 3}, Vec3(1, 1, 1), Vec3::Zero(), 5});
  const std::vector<int> nodes = SurfaceNodes(mesh);
  EXPECT_EQ(nodes.size(), 56u);
  EXPECT_TRUE(std::is_sorted(nodes.begin(), nodes.end()));
  for (int n : nodes) {
    const Vec3& x = mesh.rest_positions()[n];
    EXPECT_TRUE((x.array() < 1e-12).any() || (x.array() > 1 - 1e-12).any()) << n;
  }
}

TEST(TetMeshTest, RejectsEmptyMesh) {
  EXPECT_THAT(BuildError({Vec3::Zero()}, {}), HasSubstr("no tetrahedra"));
}

TEST(TetMeshTest, RejectsOutOfRangeIndex) {
  auto tets = TwoTets();
  tets[1][2] = 7;
  EXPECT_EQ(BuildError(TwoTetPositions(), tets), "tet 1: node index 7 out of range [0, 5)");
}

TEST(TetMeshTest, RejectsRepeatedIndex) {
  EXPECT_EQ(BuildError(TwoTetPositions(), {{0, 1, 2, 3}, {1, 4, 1, 3}}),
            "tet 1: node 1 appears twice");
}

TEST(TetMeshTest, RejectsDegenerateTet) {
  auto x = TwoTetPositions();
  x[4] = (x[1] + x[2] + x[3]) / 3.0;  // on the shared face: tet 1 has zero volume
  EXPECT_THAT(BuildError(x, TwoTets()), HasSubstr("tet 1: degenerate"));
}

TEST(TetMeshTest, RejectsInvertedTet) {
  EXPECT_THAT(BuildError(TwoTetPositions(), {{0, 1, 2, 3}, {1, 2, 4, 3}}),
              HasSubstr("tet 1: inverted"));
}

TEST(TetMeshTest, RejectsUnusedNode) {
  auto x = TwoTetPositions();
  x.push_back(Vec3(5, 5, 5));
  EXPECT_EQ(BuildError(x, TwoTets()), "node 5 is used by no tetrahedron (1 unused node(s) in all)");
}

TEST(TetMeshTest, RejectsNonFinitePosition) {
  auto x = TwoTetPositions();
  x[2].y() = NAN;
  EXPECT_EQ(BuildError(x, TwoTets()), "node 2: position is not finite");
}

TEST(TetMeshTest, RejectsFaceSharedByThreeTets) {
  auto x = TwoTetPositions();
  x.push_back(Vec3(0.6, 0.6, 0.6));  // a third tet on face (1, 2, 3), overlapping tet 1
  EXPECT_THAT(BuildError(x, {{0, 1, 2, 3}, {1, 4, 2, 3}, {1, 5, 2, 3}}),
              HasSubstr("is shared by 3 tets"));
}

TEST(TetMeshTest, WarnsAboutNonManifoldSurfaceAndDisconnectedParts) {
  // Two tets touching along the edge 0-1 only.
  const std::vector<Vec3> x = {Vec3(0, 0, 0), Vec3(1, 0, 0),  Vec3(0, 1, 0),
                               Vec3(0, 0, 1), Vec3(0, -1, 0), Vec3(0, 0, -1)};
  std::vector<std::string> warnings;
  TetMesh::Build(x, {{0, 1, 2, 3}, {0, 1, 4, 5}}, &warnings);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_THAT(warnings[0], HasSubstr("surface is not manifold: 1 edge(s)"));
  EXPECT_THAT(warnings[1], HasSubstr("2 parts"));
}

TEST(TetMeshTest, ReorientsAMeshWrittenWithTheOppositeConvention) {
  std::vector<Tet> tets = {{0, 1, 3, 2}, {1, 4, 3, 2}};
  EXPECT_TRUE(OrientIfUniformlyNegative(TwoTetPositions(), &tets));
  EXPECT_NO_THROW(TetMesh::Build(TwoTetPositions(), tets));
  std::vector<Tet> mixed = {{0, 1, 2, 3}, {1, 4, 3, 2}};
  EXPECT_FALSE(OrientIfUniformlyNegative(TwoTetPositions(), &mixed));
  EXPECT_EQ(mixed[1][2], 3);  // untouched
}

}  // namespace
}  // namespace hapfem
