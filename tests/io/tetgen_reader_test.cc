#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "solver/io/input_error.h"
#include "solver/io/mesh_file.h"
#include "temp_file.h"

namespace hapfem::io {
namespace {

const std::string kDataDir = HAPFEM_TEST_DATA_DIR;

TEST(TetgenReaderTest, ReadsOneBasedFilesWithCommentsAndReorients) {
  // The fixture's tets are all negatively oriented (the opposite convention).
  const TetMesh from_node = ReadMeshFile(kDataDir + "/cube.node");
  const TetMesh from_ele = ReadMeshFile(kDataDir + "/cube.ele");
  EXPECT_EQ(from_node.num_nodes(), 8);
  EXPECT_EQ(from_node.num_tets(), 5);
  EXPECT_NEAR(from_node.total_rest_volume(), 1.0, 1e-15);
  EXPECT_EQ(from_node.tets(), from_ele.tets());
}

TEST(TetgenReaderTest, RejectsBrokenFilesNamingFileAndLine) {
  const testing::TempDir dir;
  const std::string nodes = "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n";
  const auto error = [&](const std::string& node_text, const std::string& ele_text) {
    dir.Write("m.node", node_text);
    dir.Write("m.ele", ele_text);
    try {
      ReadMeshFile(dir.path() / "m.node");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string node_file = (dir.path() / "m.node").string();
  const std::string ele_file = (dir.path() / "m.ele").string();
  EXPECT_EQ(error(nodes, "1 4 0\n0 0 1 2 3\n"), "no error");
  EXPECT_EQ(error(nodes, "1 4 0\n0 0 1 2 4\n"), ele_file + ":2: node index 4 out of range [0, 4)");
  EXPECT_EQ(error("4 2 0 0\n", "1 4 0\n"), node_file + ":1: expected dimension 3, got '4 2 0 0'");
  EXPECT_EQ(
      error("4 3 0 0\n0 0 0 0\n2 1 0 0\n", "1 4 0\n"),
      node_file + ":3: point index 2: expected 1 (points are numbered consecutively from 0 or 1)");
  EXPECT_EQ(error(nodes, "1 6 0\n"),
            ele_file + ":1: expected 4 or 10 nodes per tetrahedron, got '1 6 0'");
  EXPECT_EQ(
      error(nodes, "2 4 0\n0 0 1 2 3\n"),
      ele_file + ":2: expected a tetrahedron line '<index> <n1> <n2> <n3> <n4>', got end of file");
  EXPECT_EQ(error(nodes + "4 5 5 5\n", "1 4 0\n0 0 1 2 3\n"),
            "no error");  // the header's count rules: the extra line is never read
}

}  // namespace
}  // namespace hapfem::io
