// Reading surfaces (mesher/surface_file.h): the formats docs/MESHING.md names give the same
// surface, units scale it, and unreadable files are named with what is wrong.
#include "mesher/surface_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "mesher/surface_check.h"
#include "solver/io/input_error.h"
#include "temp_file.h"
#include "test_surfaces.h"

namespace hapfem::mesher {
namespace {

using ::testing::HasSubstr;

std::string ReadError(const std::filesystem::path& path) {
  try {
    ReadSurfaceFile(path);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SurfaceFileTest, EveryFormatGivesTheSameSurface) {
  const hapfem::testing::TempDir dir;
  const SurfaceMesh sphere = testing::Icosphere(0.05, 3);
  const double volume = CheckSurface(sphere, "sphere").volume_m3;
  const std::pair<std::string, std::string> files[] = {{"ascii.stl", testing::StlAscii(sphere)},
                                                       {"binary.stl", testing::StlBinary(sphere)},
                                                       {"sphere.obj", testing::Obj(sphere)},
                                                       {"sphere.ply", testing::PlyAscii(sphere)}};
  for (const auto& [name, text] : files) {
    SCOPED_TRACE(name);
    const SurfaceMesh read = ReadSurfaceFile(dir.Write(name, text));
    // An STL repeats each vertex in each of its facets: merged back into 642.
    EXPECT_EQ(read.vertices_m.size(), sphere.vertices_m.size());
    EXPECT_EQ(read.triangles.size(), sphere.triangles.size());
    // Binary STL holds floats: 1e-6 relative.
    EXPECT_NEAR(CheckSurface(read, name).volume_m3, volume, 1e-6 * volume);
  }
}

TEST(SurfaceFileTest, PolygonsAreSplitAndUnitsScale) {
  const hapfem::testing::TempDir dir;
  // A 10 mm cube in millimetres, its faces as quads.
  const std::string cube =
      "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 0 0 10\nv 10 0 10\nv 10 10 10\nv 0 10 10\n"
      "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  const SurfaceMesh read = ReadSurfaceFile(dir.Write("cube.obj", cube), 0.001);
  EXPECT_EQ(read.triangles.size(), 12u);
  EXPECT_NEAR(CheckSurface(read, "cube.obj").volume_m3, 1e-6, 1e-18);
}

TEST(SurfaceFileTest, UnreadableFilesAreNamed) {
  const hapfem::testing::TempDir dir;
  EXPECT_THAT(ReadError(dir.path() / "missing.stl"),
              HasSubstr("missing.stl: cannot open surface file"));
  EXPECT_THAT(ReadError(dir.Write("points.xyz", "0 0 0\n")),
              HasSubstr("points.xyz: not a surface format this build reads"));
  EXPECT_THAT(ReadError(dir.Write("empty.stl", "")),
              HasSubstr("empty.stl: cannot read the surface"));
  EXPECT_THAT(ReadError(dir.Write("lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n")),
              HasSubstr("lines.obj: "));
  // Huge: refused from its size, before a byte is read.
  const std::filesystem::path huge = dir.Write("huge.stl", "");
  std::filesystem::resize_file(huge, io::kMaxMeshFileBytes + 1);
  EXPECT_THAT(ReadError(huge), HasSubstr("huge.stl: is 536870913 bytes, more than the 536870912"));
}

}  // namespace
}  // namespace hapfem::mesher
