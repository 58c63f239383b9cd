#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "solver/io/input_error.h"
#include "solver/io/mesh_file.h"
#include "temp_file.h"

namespace hapfem::io {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

const std::string kDataDir = HAPFEM_TEST_DATA_DIR;

std::string ReadError(const std::filesystem::path& path) {
  try {
    ReadMeshFile(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// A valid 2.2 file whose line `line` (1-based) is replaced.
std::string Gmsh22WithLine(int line, const std::string& replacement) {
  std::string text =
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n"
      "1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n"
      "$Elements\n1\n1 4 2 0 1 1 2 3 4\n$EndElements\n";
  size_t start = 0;
  for (int i = 1; i < line; ++i) start = text.find('\n', start) + 1;
  text.replace(start, text.find('\n', start) - start, replacement);
  return text;
}

TEST(GmshReaderTest, ReadsVersion22KeepingOnlyTetrahedra) {
  const TetMesh mesh = ReadMeshFile(kDataDir + "/cube_v22.msh");
  EXPECT_EQ(mesh.num_nodes(), 8);
  EXPECT_EQ(mesh.num_tets(), 5);
  EXPECT_NEAR(mesh.total_rest_volume(), 1.0, 1e-15);
  EXPECT_EQ(mesh.surface().size(), 12u);
}

TEST(GmshReaderTest, ReadsVersion41) {
  const TetMesh mesh = ReadMeshFile(kDataDir + "/cube_v41.msh", 0.001);  // millimetres
  EXPECT_EQ(mesh.num_nodes(), 8);
  EXPECT_EQ(mesh.num_tets(), 5);
  EXPECT_NEAR(mesh.total_rest_volume(), 1e-9, 1e-24);
}

TEST(GmshReaderTest, BothVersionsGiveTheSameMesh) {
  const TetMesh a = ReadMeshFile(kDataDir + "/cube_v22.msh");
  const TetMesh b = ReadMeshFile(kDataDir + "/cube_v41.msh");
  EXPECT_EQ(a.tets(), b.tets());
  EXPECT_EQ(a.rest_positions(), b.rest_positions());
}

TEST(GmshReaderTest, KeepsEachTetsPhysicalGroup) {
  std::vector<int> groups;
  ReadMeshFile(kDataDir + "/cube_v22.msh", 1.0, nullptr, &groups);  // 2.2: the first tag
  EXPECT_EQ(groups, std::vector<int>(5, 1));
  ReadMeshFile(kDataDir + "/cube_v41.msh", 1.0, nullptr, &groups);  // a volume of no group
  EXPECT_EQ(groups, std::vector<int>(5, 0));
  // 4.1 through $Entities, as hapfem-mesh --region writes it: volume 2 is physical group 7.
  const testing::TempDir dir;
  const std::string two_volumes =
      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n1 0 0 2\n"
      "1 0 0 0 0\n1 0 0 0 1 1 1 1 3 0\n2 0 0 0 1 1 1 2 7 8 0\n$EndEntities\n"
      "$Nodes\n1 5 1 5\n3 1 0 5\n1\n2\n3\n4\n5\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n"
      "$EndNodes\n$Elements\n2 2 1 2\n3 1 4 1\n1 1 2 3 4\n3 2 4 1\n2 2 3 4 5\n$EndElements\n";
  ReadMeshFile(dir.Write("two.msh", two_volumes), 1.0, nullptr, &groups);
  EXPECT_EQ(groups, (std::vector<int>{3, 7}));
}

TEST(GmshReaderTest, RejectsBrokenFilesNamingTheLine) {
  const testing::TempDir dir;
  const auto error = [&](int line, const std::string& replacement) {
    return ReadError(dir.Write("m.msh", Gmsh22WithLine(line, replacement)));
  };
  const std::string file = (dir.path() / "m.msh").string();
  EXPECT_EQ(error(7, "2 1 zero 0"),
            file + ":7: expected node y coordinate (a finite number), got 'zero'");
  EXPECT_EQ(error(2, "2.2 1 8"),
            file + ":2: binary .msh is not supported: save the mesh as ASCII (gmsh option -bin 0)");
  EXPECT_EQ(error(2, "3.0 0 8"), file + ":2: unsupported .msh version 3.0: expected 2.2 or 4.1");
  EXPECT_EQ(error(10, "$EndNode"), file + ":10: expected $EndNodes, got '$EndNode'");
  EXPECT_EQ(error(13, "1 4 2 0 1 1 2 3 9"),
            file + ":13: tetrahedron uses node tag 9, which $Nodes does not define");
  EXPECT_EQ(error(13, "1 4 2 0 1 1 2 3"),
            file + ":13: expected 4 node tags of a tetrahedron, got '1 4 2 0 1 1 2 3'");
  EXPECT_EQ(error(13, "1 2 2 0 1 1 2 3"),
            file + ": no tetrahedra (element type 4 or 11) in $Elements");
  EXPECT_EQ(error(13, "1 4 2 0 1 1 3 2 4"),  // a single tet, inverted: re-oriented, accepted
            "no error");
  EXPECT_EQ(error(6, "1 0 0 0 extra"), "no error");  // trailing tokens are ignored
  EXPECT_EQ(error(9, "4 0 1 0"),
            file + ":13: tet 0: degenerate (volume 0 m^3, longest edge 1.414 m)");
}

TEST(GmshReaderTest, RejectsTruncatedFileAndUnknownFormat) {
  const testing::TempDir dir;
  const auto truncated =
      dir.Write("t.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n");
  EXPECT_EQ(ReadError(truncated),
            truncated.string() + ":6: expected a node line 'tag x y z', got end of file");
  EXPECT_THAT(ReadError(dir.Write("t.obj", "v 0 0 0\n")), HasSubstr("unknown mesh format '.obj'"));
  EXPECT_THAT(ReadError(dir.path() / "missing.msh"),
              HasSubstr("missing.msh: cannot open mesh file"));
}

}  // namespace
}  // namespace hapfem::io
