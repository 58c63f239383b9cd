// Material regions from surfaces inside the body (mesher/regions.h): the tets inside a region's
// surface are its physical group, written and read back as such; empty and overlapping regions
// are refused.
#include "mesher/regions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "mesher/surface_check.h"
#include "solver/io/input_error.h"
#include "solver/io/mesh_file.h"
#include "solver/tet_mesh.h"
#include "temp_file.h"
#include "test_surfaces.h"

namespace hapfem::mesher {
namespace {

TetrahedralMesh Body(int tets) {
  const SurfaceMesh sphere = testing::Icosphere(0.05, 3);
  return Tetrahedralize(sphere, CheckSurface(sphere, "body"), {.tets = tets}, "body");
}

double VolumeOfGroup(const TetrahedralMesh& m, int group) {
  double v = 0;
  for (size_t t = 0; t < m.tets.size(); ++t) {
    if (m.physical_groups[t] != group) continue;
    const auto& x = m.positions_m;
    const Tet& e = m.tets[t];
    v += SignedTetVolume(x[e[0]], x[e[1]], x[e[2]], x[e[3]]);
  }
  return v;
}

TEST(RegionsTest, TheTetsInsideARegionAreItsGroupAndReadBack) {
  TetrahedralMesh body = Body(20000);
  const double radius = 0.02;
  TagRegions({{testing::Icosphere(radius, 3, Vec3(0.01, 0, 0)), "tumour.obj"}}, &body);
  // By centroid: the region's volume to within the tets along its surface (edge ~ 2.6 mm).
  const double sphere = 4.0 / 3.0 * M_PI * std::pow(radius, 3);
  EXPECT_NEAR(VolumeOfGroup(body, 2), sphere, 0.15 * sphere);

  const hapfem::testing::TempDir dir;
  WriteGmsh41(body, dir.path() / "body.msh");
  // Read back (the file holds the tets group by group): each tet with its group.
  std::vector<int> groups;
  const TetMesh read = io::ReadMeshFile(dir.path() / "body.msh", 1.0, nullptr, &groups);
  std::map<Tet, int> group_of;
  for (size_t t = 0; t < body.tets.size(); ++t) group_of[body.tets[t]] = body.physical_groups[t];
  ASSERT_EQ(read.num_tets(), static_cast<int>(body.tets.size()));
  for (int t = 0; t < read.num_tets(); ++t) EXPECT_EQ(groups[t], group_of.at(read.tets()[t]));
}

TEST(RegionsTest, EmptyAndOverlappingRegionsAreRefused) {
  const auto error = [](const std::vector<RegionSurface>& regions) {
    TetrahedralMesh body = Body(2000);
    try {
      TagRegions(regions, &body);
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error({{testing::Icosphere(0.01, 1, Vec3(1, 0, 0)), "far.obj"}}),
            "far.obj: holds no tet of the body: it is outside it or smaller than its tets (give "
            "a smaller --edge-m or more --tets)");
  EXPECT_EQ(error({{testing::Icosphere(0.02, 2), "a.obj"},
                   {testing::Icosphere(0.02, 2, Vec3(0.01, 0, 0)), "b.obj"}}),
            "b.obj: overlaps the region a.obj (regions may not overlap)");
}

}  // namespace
}  // namespace hapfem::mesher
