#include "solver/group_count.h"

#include <gtest/gtest.h>

#include "solver/experiments/experiments.h"
#include "solver/grouped_solver.h"
#include "solver/partition.h"
#include "solver/rotation_spread.h"

namespace hapfem {
namespace {

const RotationFit kFit = GroupedSolverSettings{}.rotation_fit;

TEST(GroupCountTest, CandidatesNeedEnoughTetsPerGroup) {
  EXPECT_EQ(GroupCountCandidates(1280), (std::vector<int>{2, 4, 6, 8, 12, 16, 24, 32}));
  EXPECT_EQ(GroupCountCandidates(450, 100), (std::vector<int>{2, 4}));
  EXPECT_EQ(GroupCountCandidates(199), (std::vector<int>{2, 4, 6, 8}));
  EXPECT_TRUE(GroupCountCandidates(39).empty());
}

TEST(GroupCountTest, RotationSpreadIsZeroForARigidTurnAndTheTurnBetweenTwoParts) {
  const FemModel model = experiments::MakeBeam({});  // 0.4 m along x, 1280 tets
  const PartitionSettings halves{PartitionMethod::kSlabs, 2, 0};
  const std::vector<int> group_of_tet = PartitionTets(model.mesh(), halves);
  // The whole body turned by 1 rad: every element turns with its group.
  const Mat3 turn = Eigen::AngleAxisd(1.0, Vec3(0.3, -0.4, 0.5).normalized()).toRotationMatrix();
  Eigen::VectorXd x(model.num_dofs());
  for (int i = 0; i < model.num_nodes(); ++i)
    NodeOf(x, i) = turn * model.mesh().rest_positions()[i] + Vec3(0.1, 0.2, 0.3);
  EXPECT_LT(MaxRotationSpread(
                model, group_of_tet,
                FittedGroupRotations(model, group_of_tet, 2, RotationFit::kShapeMatching, x), x),
            1e-9);
  // Against one rotation for the whole body, the same shape with the far half also turned 0.2
  // rad about the mid-plane's axis shows about half the kink in each half.
  const double kink = 0.2;
  const Mat3 bend = Eigen::AngleAxisd(kink, Vec3::UnitY()).toRotationMatrix();
  for (int i = 0; i < model.num_nodes(); ++i) {
    const Vec3 p = model.mesh().rest_positions()[i];
    NodeOf(x, i) = p.x() > 0.2 ? Vec3(Vec3(0.2, 0, 0) + bend * (p - Vec3(0.2, 0, 0))) : p;
  }
  const std::vector<int> one_group(model.mesh().num_tets(), 0);
  const double single = MaxRotationSpread(
      model, one_group, FittedGroupRotations(model, one_group, 1, RotationFit::kShapeMatching, x),
      x);
  EXPECT_GT(single, 0.35 * kink);
  EXPECT_LT(single, 0.65 * kink);
  // Two groups split at the kink: only the elements across it turn against their group.
  EXPECT_LT(MaxRotationSpread(
                model, group_of_tet,
                FittedGroupRotations(model, group_of_tet, 2, RotationFit::kShapeMatching, x), x),
            single);
}

TEST(GroupCountTest, TheDeformationGradientFitGivesOneElementItsPolarRotation) {
  // Every element its own group, the body stretched 30 % along one diagonal and turned: the
  // fit of A = sum V F is each element's polar rotation (spread 0); shape matching's rotation of
  // F J is not, J the tet's inertia, whenever the strain and J do not commute.
  const FemModel model = experiments::MakeBeam({});
  std::vector<int> own_group(model.mesh().num_tets());
  for (int t = 0; t < model.mesh().num_tets(); ++t) own_group[t] = t;
  const Vec3 d = Vec3(1, 1, 0).normalized();
  const Mat3 stretch = Mat3::Identity() + 0.3 * d * d.transpose();
  const Mat3 turn = Eigen::AngleAxisd(0.7, Vec3(0.2, 0.9, -0.3).normalized()).toRotationMatrix();
  Eigen::VectorXd x(model.num_dofs());
  for (int i = 0; i < model.num_nodes(); ++i)
    NodeOf(x, i) = turn * stretch * model.mesh().rest_positions()[i];
  const int n = model.mesh().num_tets();
  EXPECT_LT(MaxRotationSpread(
                model, own_group,
                FittedGroupRotations(model, own_group, n, RotationFit::kDeformationGradient, x), x),
            1e-9);
  EXPECT_GT(MaxRotationSpread(
                model, own_group,
                FittedGroupRotations(model, own_group, n, RotationFit::kShapeMatching, x), x),
            1e-2);
}

TEST(GroupCountTest, ChoosesTheSmallestCountWithinTheTolerance) {
  // The 1 m cantilever at qL^3/EI = 10 (tip drop 0.6 L on 40 x 2 x 2 cells): the spread falls
  // with the count, and 12 groups are the first within 0.1 rad (measured 0.096 rad; 8 groups:
  // 0.146).
  const FemModel model = experiments::MakeBeam(experiments::SlenderBeam(10.0, {40, 2, 2}));
  const GroupCountChoice choice =
      ChooseGroupCount(model, {PartitionMethod::kSlabs, 0, 0}, kFit, 0.1);
  ASSERT_TRUE(choice.equilibrium_converged);
  ASSERT_TRUE(choice.within_tolerance);
  ASSERT_GE(choice.candidates.size(), 2u);
  EXPECT_EQ(choice.groups, choice.candidates.back().groups);
  EXPECT_LE(choice.candidates.back().rotation_spread_rad, 0.1);
  for (size_t i = 0; i + 1 < choice.candidates.size(); ++i) {
    EXPECT_GT(choice.candidates[i].rotation_spread_rad, 0.1);
    EXPECT_GT(choice.candidates[i].rotation_spread_rad,
              choice.candidates[i + 1].rotation_spread_rad);
  }
  EXPECT_EQ(choice.groups, 12);
  // The same scene chooses the same count every time (nothing is timed).
  EXPECT_EQ(ChooseGroupCount(model, {PartitionMethod::kSlabs, 0, 0}, kFit, 0.1).groups,
            choice.groups);
}

TEST(GroupCountTest, ABodyWithoutLoadsGetsTwoGroups) {
  experiments::BeamSpec spec;
  spec.load_factor = 0.0;
  const GroupCountChoice choice = ChooseGroupCount(experiments::MakeBeam(spec), {}, kFit);
  EXPECT_EQ(choice.groups, 2);
  EXPECT_TRUE(choice.within_tolerance);
  EXPECT_EQ(choice.candidates.front().rotation_spread_rad, 0.0);
}

TEST(GroupCountTest, TakesTheLargestCandidateWhenNoneMeetsTheTolerance) {
  const FemModel model = experiments::MakeBeam(experiments::SlenderBeam(10.0, {40, 2, 2}));
  const GroupCountChoice choice = ChooseGroupCount(model, {}, kFit, 1e-4);
  EXPECT_FALSE(choice.within_tolerance);
  EXPECT_EQ(choice.groups, GroupCountCandidates(model.mesh().num_tets()).back());
  EXPECT_NE(DescribeGroupCountChoice(choice, 1e-4).find("no candidate met it"), std::string::npos);
}

}  // namespace
}  // namespace hapfem
