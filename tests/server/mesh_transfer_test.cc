#include "server/mesh_transfer.h"

#include <gtest/gtest.h>

#include <vector>

namespace hapfem::server {
namespace {

using Part = wire::MeshPart;

std::vector<int> TakeAll(MeshTransfer* t, Part part) {
  std::vector<int> taken;
  while (const std::optional<MeshTransfer::Chunk> c = t->Take()) {
    EXPECT_EQ(c->part, part);
    taken.push_back(c->index);
  }
  return taken;
}

TEST(MeshTransferTest, ARequestQueuesEveryChunkOnceAndARepeatWhileOnItsWayAddsNothing) {
  MeshTransfer t;
  ASSERT_TRUE(t.Request(3, Part::RestPositions, 4));
  EXPECT_EQ(t.pending(), 4u);
  EXPECT_FALSE(t.Request(3, Part::RestPositions, 4));  // a MeshRequest every ms costs nothing
  EXPECT_EQ(t.pending(), 4u);
  EXPECT_EQ(TakeAll(&t, Part::RestPositions), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(t.pending(), 0u);
  EXPECT_TRUE(t.Request(3, Part::RestPositions, 4));  // done: it may be asked for again
}

TEST(MeshTransferTest, RestPositionsGoBeforeTrianglesAndMissingChunksAreSentAgain) {
  MeshTransfer t;
  t.Request(1, Part::Triangles, 3);
  t.Request(1, Part::RestPositions, 2);
  std::vector<std::pair<Part, int>> order;
  while (const auto c = t.Take()) order.push_back({c->part, c->index});
  EXPECT_EQ(order, (std::vector<std::pair<Part, int>>{{Part::RestPositions, 0},
                                                      {Part::RestPositions, 1},
                                                      {Part::Triangles, 0},
                                                      {Part::Triangles, 1},
                                                      {Part::Triangles, 2}}));
  // Chunks 2 and 0 of the triangles were lost; 7 is past the part and 0 is named twice.
  const std::vector<uint16_t> missing = {2, 0, 7, 0};
  EXPECT_EQ(t.Missing(1, Part::Triangles, missing), 2);
  EXPECT_EQ(TakeAll(&t, Part::Triangles), (std::vector<int>{0, 2}));
  // About another mesh version: nothing.
  EXPECT_EQ(t.Missing(2, Part::Triangles, missing), 0);
  EXPECT_EQ(t.pending(), 0u);
}

TEST(MeshTransferTest, ANewMeshDropsWhatWasQueuedForTheOld) {
  MeshTransfer t;
  t.Request(1, Part::RestPositions, 5);
  ASSERT_TRUE(t.Take());
  t.Forget(2);  // the scene changed
  EXPECT_EQ(t.pending(), 0u);
  EXPECT_EQ(t.mesh_version(), 2u);
  EXPECT_FALSE(t.Take());
  // A request for the new mesh while the old one was on its way starts over.
  t.Request(1, Part::Triangles, 3);
  ASSERT_TRUE(t.Request(4, Part::Triangles, 2));
  EXPECT_EQ(t.mesh_version(), 4u);
  EXPECT_EQ(TakeAll(&t, Part::Triangles), (std::vector<int>{0, 1}));
}

}  // namespace
}  // namespace hapfem::server
