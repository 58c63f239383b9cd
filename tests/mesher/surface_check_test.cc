// The surface checks (mesher/surface_check.h): a closed sphere passes with its volume, and each
// way a surface can fail to bound a solid is refused with what, where and what to do.
#include "mesher/surface_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "solver/io/input_error.h"
#include "test_surfaces.h"

namespace hapfem::mesher {
namespace {

using ::testing::HasSubstr;

std::string CheckError(const SurfaceMesh& s) {
  try {
    CheckSurface(s, "s.stl");
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "no error";
}

// A tetrahedron's closed surface, normals out, on vertices a..d of `s` (added).
void AddTetrahedron(SurfaceMesh* s, const Vec3& corner, double size) {
  const int b = static_cast<int>(s->vertices_m.size());
  s->vertices_m.insert(s->vertices_m.end(), {corner, corner + Vec3(size, 0, 0),
                                             corner + Vec3(0, size, 0), corner + Vec3(0, 0, size)});
  s->triangles.insert(
      s->triangles.end(),
      {{b, b + 2, b + 1}, {b, b + 1, b + 3}, {b, b + 3, b + 2}, {b + 1, b + 2, b + 3}});
}

TEST(SurfaceCheckTest, AClosedSphereEnclosesItsVolume) {
  const SurfaceSummary s = CheckSurface(testing::Icosphere(0.05, 4), "sphere");
  EXPECT_EQ(s.triangles, 5120);
  EXPECT_EQ(s.vertices, 2562);
  EXPECT_EQ(s.shells, 1);
  // The inscribed polyhedron: a little less than the sphere (0.3 % at 5,120 triangles).
  const double sphere = 4.0 / 3.0 * M_PI * std::pow(0.05, 3);
  EXPECT_LT(s.volume_m3, sphere);
  EXPECT_GT(s.volume_m3, 0.995 * sphere);
  EXPECT_NEAR(s.area_m2, 4 * M_PI * 0.05 * 0.05, 0.01 * 4 * M_PI * 0.05 * 0.05);
}

TEST(SurfaceCheckTest, SeparateBodiesAreShellsOfTheirOwn) {
  const SurfaceSummary s = CheckSurface(
      testing::Joined(testing::Icosphere(0.05, 2), testing::Icosphere(0.02, 2, Vec3(0.2, 0, 0))),
      "two");
  EXPECT_EQ(s.shells, 2);
  EXPECT_EQ(s.shell_of_triangle.front(), 0);
  EXPECT_EQ(s.shell_of_triangle.back(), 1);
}

TEST(SurfaceCheckTest, EachFlawIsNamedWithWhereAndWhatToDo) {
  const SurfaceMesh sphere = testing::Icosphere(0.05, 2);

  SurfaceMesh open = sphere;
  open.triangles.pop_back();
  EXPECT_THAT(CheckError(open),
              HasSubstr("s.stl: is not closed: 3 edges border one triangle only (holes), the "
                        "first the edge ("));
  EXPECT_THAT(CheckError(open), HasSubstr("close the holes"));

  SurfaceMesh crowded = sphere;
  crowded.triangles.push_back(crowded.triangles.front());
  EXPECT_THAT(CheckError(crowded),
              HasSubstr("s.stl: is not manifold: 3 edges border three or more triangles"));

  SurfaceMesh touching;  // two tetrahedra sharing one corner
  AddTetrahedron(&touching, Vec3::Zero(), 1.0);
  AddTetrahedron(&touching, Vec3(1.0, 0, 0), 1.0);
  for (Triangle& t : touching.triangles)
    for (int& v : t)
      if (v == 4) v = 1;  // the second's first corner is the first's second
  EXPECT_THAT(CheckError(touching),
              HasSubstr("s.stl: is not manifold: two parts touch at the vertex (1, 0, 0) m"));

  SurfaceMesh misoriented = sphere;
  std::swap(misoriented.triangles[7][1], misoriented.triangles[7][2]);
  EXPECT_THAT(CheckError(misoriented), HasSubstr("s.stl: is not consistently oriented"));

  SurfaceMesh inverted = sphere;
  FlipNormals(&inverted);
  EXPECT_THAT(CheckError(inverted), HasSubstr("s.stl: faces inward: the shell of triangle 0"));
  EXPECT_THAT(CheckError(inverted), HasSubstr("--flip-normals"));
  FlipNormals(&inverted);
  EXPECT_EQ(CheckError(inverted), "no error");

  const SurfaceMesh crossing =
      testing::Joined(sphere, testing::Icosphere(0.04, 2, Vec3(0.031, 0.007, 0.003)));
  EXPECT_THAT(CheckError(crossing), HasSubstr("s.stl: intersects itself: triangle "));

  const SurfaceMesh nested =
      testing::Joined(sphere, testing::Icosphere(0.01, 1, Vec3(0.001, 0.002, 0.003)));
  EXPECT_THAT(CheckError(nested), HasSubstr("s.stl: has a shell inside another"));

  SurfaceMesh flat = sphere;
  flat.vertices_m[flat.triangles[3][2]] =
      0.5 * (flat.vertices_m[flat.triangles[3][0]] + flat.vertices_m[flat.triangles[3][1]]);
  EXPECT_THAT(CheckError(flat), HasSubstr("has no area"));

  EXPECT_EQ(CheckError(SurfaceMesh{}), "s.stl: holds no triangle");
}

}  // namespace
}  // namespace hapfem::mesher
