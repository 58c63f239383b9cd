#include "solver/box_mesh.h"

#include <gtest/gtest.h>

#include "solver/validation.h"

namespace hapfem {
namespace {

class BoxMeshSplitTest : public ::testing::TestWithParam<int> {};

TEST_P(BoxMeshSplitTest, TetsArePositiveAndVolumesSumToTheBox) {
  const BoxMeshSpec spec{{5, 3, 2}, Vec3(0.4, 0.1, 0.15), Vec3(-0.1, 0.2, 0.0), GetParam()};
  const TetMesh mesh = GenerateBoxMesh(spec);
  EXPECT_EQ(mesh.num_tets(), 5 * 3 * 2 * GetParam());
  EXPECT_EQ(mesh.num_nodes(), 6 * 4 * 3);
  const double cell_volume = 0.4 * 0.1 * 0.15 / 30;
  for (int t = 0; t < mesh.num_tets(); ++t) EXPECT_GT(mesh.rest_volume(t), 0.05 * cell_volume);
  EXPECT_NEAR(mesh.total_rest_volume(), 0.4 * 0.1 * 0.15, 1e-15);
}

TEST_P(BoxMeshSplitTest, FacesConformSoOnlyTheBoxFacesAreSurface) {
  // A non-conforming split would leave interior faces unpaired, i.e. extra surface triangles.
  const TetMesh mesh = GenerateBoxMesh({{4, 3, 2}, Vec3(1, 1, 1), Vec3::Zero(), GetParam()});
  EXPECT_EQ(mesh.surface().size(), 2u * 2 * (4 * 3 + 3 * 2 + 4 * 2));
}

INSTANTIATE_TEST_SUITE_P(FiveAndSix, BoxMeshSplitTest, ::testing::Values(5, 6));

TEST(BoxMeshTest, NodesAreNumberedXFastest) {
  const TetMesh mesh = GenerateBoxMesh({{2, 1, 1}, Vec3(2, 1, 1), Vec3::Zero(), 6});
  EXPECT_TRUE(mesh.rest_positions()[1].isApprox(Vec3(1, 0, 0)));
  EXPECT_TRUE(mesh.rest_positions()[3].isApprox(Vec3(0, 1, 0)));
  EXPECT_TRUE(mesh.rest_positions()[6].isApprox(Vec3(0, 0, 1)));
}

TEST(BoxMeshTest, RejectsBadSpecsNamingTheField) {
  const auto expect_error = [](const BoxMeshSpec& spec, const std::string& field) {
    try {
      GenerateBoxMesh(spec);
      ADD_FAILURE() << "no error for " << field;
    } catch (const ValidationError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  expect_error({{0, 1, 1}, Vec3(1, 1, 1), Vec3::Zero(), 6}, "mesh.box.cells[0]");
  expect_error({{1, 1, 1}, Vec3(1, -1, 1), Vec3::Zero(), 6}, "mesh.box.size_m[1]");
  expect_error({{1, 1, 1}, Vec3(1, 1, NAN), Vec3::Zero(), 6}, "mesh.box.size_m[2]");
  expect_error({{1, 1, 1}, Vec3(1, 1, 1), Vec3::Zero(), 4}, "mesh.box.tets_per_cell");
}

}  // namespace
}  // namespace hapfem
