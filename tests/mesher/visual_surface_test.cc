// Reading a render mesh (mesher/visual_surface.h): vertices split where normals or texture
// coordinates differ, normals made where the file has none, units, and errors named.
#include "mesher/visual_surface.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "solver/io/input_error.h"
#include "temp_file.h"

namespace hapfem::mesher {
namespace {

using ::testing::HasSubstr;

// A unit cube in mm with one normal and one texture square per face (an artist's flat-shaded
// box): 8 positions, 24 vertices once split.
std::string FlatCubeObj(bool normals_and_uvs) {
  std::string obj;
  for (int i = 0; i < 8; ++i)
    obj += "v " + std::to_string(i & 1) + " " + std::to_string((i >> 1) & 1) + " " +
           std::to_string((i >> 2) & 1) + "\n";
  obj += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
  const char* normals[] = {"-1 0 0", "1 0 0", "0 -1 0", "0 1 0", "0 0 -1", "0 0 1"};
  for (const char* n : normals) obj += std::string("vn ") + n + "\n";
  // Each face counter-clockwise seen from outside (1-based corners).
  const int faces[6][4] = {{1, 5, 7, 3}, {2, 4, 8, 6}, {1, 2, 6, 5},
                           {3, 7, 8, 4}, {1, 3, 4, 2}, {5, 6, 8, 7}};
  for (int f = 0; f < 6; ++f) {
    obj += "f";
    for (int k = 0; k < 4; ++k) {
      obj += " " + std::to_string(faces[f][k]);
      if (normals_and_uvs) obj += "/" + std::to_string(k + 1) + "/" + std::to_string(f + 1);
    }
    obj += "\n";
  }
  return obj;
}

std::string ReadError(const std::filesystem::path& path) {
  try {
    ReadVisualSurface(path);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(VisualSurfaceTest, KeepsTheArtistsNormalsAndTextureCoordinatesApartAtSeams) {
  const hapfem::testing::TempDir dir;
  const VisualSurface s = ReadVisualSurface(dir.Write("cube.obj", FlatCubeObj(true)), 0.001);
  EXPECT_EQ(s.triangles.size(), 12u);
  ASSERT_EQ(s.positions_m.size(), 24u);  // each corner once per face
  ASSERT_EQ(s.normals.size(), 24u);
  ASSERT_EQ(s.tex_coords.size(), 24u);
  for (size_t v = 0; v < s.positions_m.size(); ++v) {
    EXPECT_LE(s.positions_m[v].maxCoeff(), 0.001 + 1e-12);  // mm to m
    // A flat face's normal is one of the axes.
    EXPECT_NEAR(s.normals[v].cwiseAbs().maxCoeff(), 1.0, 1e-6);
    EXPECT_NEAR(s.normals[v].norm(), 1.0, 1e-6);
  }
  // Every triangle's vertices share its face's normal, and it points away from the centre.
  for (const Triangle& t : s.triangles) {
    const Vec3 centroid = (s.positions_m[t[0]] + s.positions_m[t[1]] + s.positions_m[t[2]]) / 3;
    EXPECT_GT(s.normals[t[0]].dot(centroid - Vec3::Constant(0.0005)), 0);
    EXPECT_EQ(s.normals[t[0]], s.normals[t[1]]);
  }
}

TEST(VisualSurfaceTest, MakesSmoothNormalsWhereTheFileHasNone) {
  const hapfem::testing::TempDir dir;
  const VisualSurface s = ReadVisualSurface(dir.Write("cube.obj", FlatCubeObj(false)));
  EXPECT_EQ(s.positions_m.size(), 8u);  // nothing to split at
  EXPECT_TRUE(s.tex_coords.empty());
  for (size_t v = 0; v < s.positions_m.size(); ++v) {
    // A corner's smooth normal points along the diagonal out of the cube.
    const Vec3 out = (s.positions_m[v] - Vec3::Constant(0.5)).normalized();
    EXPECT_GT(s.normals[v].dot(out), 0.9) << v;
  }
}

TEST(VisualSurfaceTest, UnreadableFilesAreNamedWithWhatIsWrong) {
  const hapfem::testing::TempDir dir;
  EXPECT_THAT(ReadError(dir.path() / "missing.obj"), HasSubstr("missing.obj"));
  EXPECT_THAT(ReadError(dir.Write("lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n")),
              HasSubstr("holds no triangle"));
  EXPECT_THAT(ReadError(dir.Write("cube.xyz", "0 0 0\n")), HasSubstr("not a surface format"));
}

}  // namespace
}  // namespace hapfem::mesher
