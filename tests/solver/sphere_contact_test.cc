#include "solver/sphere_contact.h"

#include <gtest/gtest.h>

#include "allocation_counter.h"
#include "solver/box_mesh.h"
#include "solver/grouped_solver.h"
#include "solver/validation.h"

namespace hapfem {
namespace {

constexpr double kDt = 1e-3;

FemModel ClampedBeam() {
  TetMesh mesh = GenerateBoxMesh({{16, 4, 4}, Vec3(0.4, 0.1, 0.1), Vec3(0, -0.05, -0.05), 5});
  BoundaryConditions bc;
  bc.fixed_nodes = NodesInBox(mesh, {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)});
  return FemModel(std::move(mesh), {5e5, 0.3, 1000.0}, {5.0, 0.0}, bc);
}

// A probe of 2 cm radius pressing `depth_m` into the top face at the free end.
SphereProbe ProbeAtTip(double depth_m) {
  SphereProbe probe;
  probe.radius_m = 0.02;
  probe.centre_m = Vec3(0.4, 0.0, 0.05 + probe.radius_m - depth_m);
  return probe;
}

// Steps the beam with the probe held still until it rests; returns the probe's reaction.
ProbeReaction PressAndSettle(const FemModel& model, const SphereProbe& probe, int steps) {
  GroupedSolverSettings settings;
  settings.partition.groups = 4;
  GroupedSolver solver(&model, settings);
  SphereContact contact(model, kDt, {});
  solver.set_contact_forces(&contact.node_forces());
  BodyState state = RestState(model);
  ProbeReaction reaction;
  for (int step = 0; step < steps; ++step) {
    contact.Compute({&probe, 1}, state.positions_m, state.velocities_m_per_s, {&reaction, 1});
    EXPECT_EQ(solver.Step(&state).outcome, GroupedOutcome::kOk);
  }
  return reaction;
}

TEST(SphereContactTest, ProbeAwayFromTheBodyTouchesNothing) {
  const FemModel model = ClampedBeam();
  SphereContact contact(model, kDt, {});
  const BodyState state = RestState(model);
  SphereProbe probe = ProbeAtTip(-0.01);  // 1 cm above the surface
  ProbeReaction reaction;
  contact.Compute({&probe, 1}, state.positions_m, state.velocities_m_per_s, {&reaction, 1});
  EXPECT_EQ(reaction.contact_count, 0);
  EXPECT_TRUE(reaction.force_n.isZero());
  EXPECT_TRUE(contact.node_forces().isZero());
}

TEST(SphereContactTest, NodeForcesBalanceTheProbeReactionAndPushOutward) {
  const FemModel model = ClampedBeam();
  SphereContact contact(model, kDt, {});
  const BodyState state = RestState(model);
  const SphereProbe probe = ProbeAtTip(0.005);
  ProbeReaction reaction;
  contact.Compute({&probe, 1}, state.positions_m, state.velocities_m_per_s, {&reaction, 1});
  ASSERT_GT(reaction.contact_count, 0);
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < model.num_nodes(); ++i) {
    const Vec3 f = NodeOf(contact.node_forces(), i);
    sum += f;
    // Each force points away from the sphere's centre (down into the beam here).
    if (!f.isZero()) {
      EXPECT_GT(f.dot(model.mesh().rest_positions()[i] - probe.centre_m), 0.0);
    }
  }
  EXPECT_LE((sum + reaction.force_n).norm(), 1e-12);
  EXPECT_GT(reaction.force_n.z(), 0.0);  // the beam pushes the probe up
  // The reported contacts are the deepest, in order, with normals towards the probe.
  for (int k = 1; k < reaction.reported; ++k)
    EXPECT_LE(reaction.contacts[k - 1].gap_m, reaction.contacts[k].gap_m);
  EXPECT_NEAR(reaction.contacts[0].gap_m, -0.005, 1e-12);
  EXPECT_GT(reaction.contacts[0].normal.z(), 0.99);
}

TEST(SphereContactTest, ForceAtRestGrowsWithTheDepthOfThePush) {
  const FemModel model = ClampedBeam();
  double previous = 0.0;
  for (double depth_m : {0.002, 0.004, 0.008}) {
    const ProbeReaction reaction = PressAndSettle(model, ProbeAtTip(depth_m), 1500);
    EXPECT_GT(reaction.force_n.z(), previous) << depth_m;
    // The push bends the beam: at rest the contact stays shallower than the probe's depth.
    EXPECT_GT(reaction.contacts[0].gap_m, -depth_m) << depth_m;
    previous = reaction.force_n.z();
  }
}

TEST(SphereContactTest, ComputeDoesNotAllocate) {
  const FemModel model = ClampedBeam();
  SphereContact contact(model, kDt, {});
  const BodyState state = RestState(model);
  const SphereProbe probes[2] = {ProbeAtTip(0.004), ProbeAtTip(-0.01)};
  ProbeReaction reactions[2];
  contact.Compute(probes, state.positions_m, state.velocities_m_per_s, reactions);
  testing::AllocationScope scope;
  for (int i = 0; i < 10; ++i)
    contact.Compute(probes, state.positions_m, state.velocities_m_per_s, reactions);
  EXPECT_EQ(scope.count(), 0);
}

TEST(SphereContactTest, SettingsOutOfRangeAreRefusedByName) {
  const FemModel model = ClampedBeam();
  EXPECT_THROW(
      {
        try {
          SphereContact(model, kDt, {.stiffness_scale = 2.0});
        } catch (const ValidationError& e) {
          EXPECT_EQ(e.field(), "contact.stiffness_scale");
          throw;
        }
      },
      ValidationError);
}

}  // namespace
}  // namespace hapfem
