#include "solver/group_count.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "solver/experiments/experiments.h"

namespace hapfem {
namespace {

TEST(GroupCountTest, CandidatesNeedEnoughTetsPerGroup) {
  EXPECT_EQ(GroupCountCandidates(1280), (std::vector<int>{2, 3, 4, 6, 8, 12}));
  EXPECT_EQ(GroupCountCandidates(450, 100), (std::vector<int>{2, 3, 4}));
  EXPECT_TRUE(GroupCountCandidates(199).empty());
}

TEST(GroupCountTest, ChoosesTheFastestCandidateThatPartitions) {
  const FemModel model = experiments::MakeBeam({});  // 16 x 4 x 4 cells, 1280 tets
  GroupedSolverSettings settings;
  const GroupCountChoice choice = ChooseGroupCount(model, settings, 10);
  ASSERT_FALSE(choice.trials.empty());
  const auto fastest = std::min_element(
      choice.trials.begin(), choice.trials.end(),
      [](const auto& a, const auto& b) { return a.step_ms_median < b.step_ms_median; });
  EXPECT_EQ(choice.groups, fastest->groups);
  for (const GroupCountTrial& t : choice.trials) {
    EXPECT_GE(t.groups, 2);
    EXPECT_GT(t.step_ms_median, 0.0);
  }
}

}  // namespace
}  // namespace hapfem
