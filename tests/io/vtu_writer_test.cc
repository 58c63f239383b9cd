#include "solver/io/vtu_writer.h"

#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "solver/box_mesh.h"
#include "solver/io/input_error.h"
#include "temp_file.h"

namespace hapfem::io {
namespace {

using ::testing::HasSubstr;

TEST(VtuWriterTest, WritesPointsCellsAndFields) {
  const TetMesh mesh = GenerateBoxMesh({{2, 1, 1}, Vec3(2, 1, 1), Vec3::Zero(), 5});
  Eigen::VectorXd x(3 * mesh.num_nodes());
  for (int i = 0; i < mesh.num_nodes(); ++i) NodeOf(x, i) = mesh.rest_positions()[i];
  const Eigen::VectorXd displacement = Eigen::VectorXd::Constant(x.size(), 0.25);
  const testing::TempDir dir;
  const auto path = dir.path() / "state.vtu";
  WriteVtu(path, mesh, x, {{"displacement_m", &displacement}});
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  EXPECT_THAT(s, HasSubstr("NumberOfPoints=\"12\" NumberOfCells=\"10\""));
  EXPECT_THAT(s, HasSubstr("Name=\"displacement_m\""));
  EXPECT_THAT(s, HasSubstr("0.25 0.25 0.25"));
  EXPECT_THAT(s, HasSubstr("</VTKFile>"));
  // Ten cells of type 10 (VTK_TETRA), offsets ending at 40.
  EXPECT_THAT(s, HasSubstr("\n40\n</DataArray>"));
}

TEST(VtuWriterTest, ReportsAnUnwritablePath) {
  const TetMesh mesh = GenerateBoxMesh({{1, 1, 1}, Vec3(1, 1, 1), Vec3::Zero(), 5});
  EXPECT_THROW(WriteVtu("/nonexistent-dir/x.vtu", mesh, Eigen::VectorXd::Zero(24)), InputError);
}

}  // namespace
}  // namespace hapfem::io
