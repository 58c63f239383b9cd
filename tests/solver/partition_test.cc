#include "solver/partition.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "solver/box_mesh.h"
#include "solver/validation.h"

namespace hapfem {
namespace {

using ::testing::HasSubstr;

TetMesh Beam() { return GenerateBoxMesh({{8, 2, 2}, Vec3(0.4, 0.1, 0.1), Vec3::Zero(), 5}); }

std::string PartitionError(const TetMesh& mesh, const PartitionSettings& s) {
  try {
    PartitionTets(mesh, s);
  } catch (const ValidationError& e) {
    return e.field() + " | " + e.what();
  }
  return "no error";
}

TEST(PartitionTest, SlabsSplitTheBeamIntoAChain) {
  const TetMesh mesh = Beam();
  const std::vector<int> group = PartitionTets(mesh, {PartitionMethod::kSlabs, 4, 0});
  const std::vector<GroupSummary> s = SummarizeGroups(mesh, group, 4);
  for (int g = 0; g < 4; ++g) EXPECT_EQ(s[g].tets, 2 * 2 * 2 * 5);
  // Interior slabs share two 3x3 cross-sections, end slabs one.
  EXPECT_EQ(s[0].shared_nodes, 9);
  EXPECT_EQ(s[1].shared_nodes, 18);
  EXPECT_EQ(s[1].nodes, 3 * 3 * 3);
  EXPECT_EQ(s[0].neighbors, std::vector<int>{1});
  EXPECT_EQ(s[2].neighbors, (std::vector<int>{1, 3}));
  EXPECT_EQ(DescribeGroups(s).substr(0, 52),
            "group 0: 40 tets, 27 nodes (9 shared), neighbours 1\n");
}

TEST(PartitionTest, SlabCutsFallBetweenLayersOfCells) {
  // 10 cells of 6 tets in 4 slabs: the equal-width cuts (2.5, 5, 7.5 cells) go through layers of
  // cells and share 12 nodes each (the old partition's: 12 / 21 / 21 / 12 shared); moved to the
  // nearest layer boundary every cut shares one 3 x 3 plane, and every slab keeps whole cells.
  const TetMesh mesh = GenerateBoxMesh({{10, 2, 2}, Vec3(0.5, 0.1, 0.1), Vec3::Zero(), 6});
  const std::vector<int> group = PartitionTets(mesh, {PartitionMethod::kSlabs, 4, 0});
  const std::vector<GroupSummary> s = SummarizeGroups(mesh, group, 4);
  EXPECT_EQ(s[0].shared_nodes, 9);
  EXPECT_EQ(s[1].shared_nodes, 18);
  EXPECT_EQ(s[2].shared_nodes, 18);
  EXPECT_EQ(s[3].shared_nodes, 9);
  constexpr int kTetsPerLayer = 2 * 2 * 6;
  for (int g = 0; g < 4; ++g) {
    EXPECT_EQ(s[g].tets % kTetsPerLayer, 0) << "group " << g << " splits a layer";
    EXPECT_THAT(s[g].tets / kTetsPerLayer, ::testing::AnyOf(2, 3)) << "group " << g;
  }
}

TEST(PartitionTest, MetisGivesConnectedNonEmptyGroupsOfSimilarSize) {
  const TetMesh mesh = GenerateBoxMesh({{6, 6, 6}, Vec3(0.1, 0.1, 0.1), Vec3::Zero(), 5});
  for (int groups : {1, 2, 3, 5, 8}) {
    const std::vector<int> group = PartitionTets(mesh, {PartitionMethod::kMetis, groups, 0});
    const std::vector<GroupSummary> s = SummarizeGroups(mesh, group, groups);
    for (const GroupSummary& g : s) {
      EXPECT_GT(g.tets, 0.7 * mesh.num_tets() / groups) << groups << " groups";
      EXPECT_LT(g.tets, 1.3 * mesh.num_tets() / groups) << groups << " groups";
    }
  }
}

TEST(PartitionTest, ImpossibleRequestsAreClearErrors) {
  const TetMesh mesh = Beam();
  EXPECT_EQ(PartitionError(mesh, {PartitionMethod::kSlabs, 0, 0}),
            "groups.count | groups.count = 0: must be in [1, 160] (the number of tets)");
  EXPECT_THAT(PartitionError(mesh, {PartitionMethod::kMetis, 161, 0}),
              HasSubstr("must be in [1, 160]"));
  EXPECT_EQ(PartitionError(mesh, {PartitionMethod::kSlabs, 2, 3}),
            "groups.slab_axis | groups.slab_axis = 3: must be 0, 1 or 2");
  // 8 cells along x cannot make 20 slabs without empty ones.
  EXPECT_THAT(PartitionError(mesh, {PartitionMethod::kSlabs, 20, 0}),
              HasSubstr("would be empty (use fewer groups)"));
}

TEST(PartitionTest, DisconnectedGroupIsRejected) {
  const TetMesh mesh = Beam();
  std::vector<int> group = PartitionTets(mesh, {PartitionMethod::kSlabs, 4, 0});
  for (int& g : group) g = g == 3 ? 0 : g;  // group 0 = the first and the last slab
  try {
    ValidatePartition(mesh, group, 3);
    FAIL();
  } catch (const ValidationError& e) {
    EXPECT_STREQ(e.what(),
                 "groups.count = 3: group 0 falls into 2 parts not connected through faces");
  }
}

}  // namespace
}  // namespace hapfem
