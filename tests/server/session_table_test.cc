#include "server/session_table.h"

#include <gtest/gtest.h>

#include <set>

namespace hapfem::server {
namespace {

asio::ip::udp::endpoint Peer(const char* address, uint16_t port) {
  return {asio::ip::make_address(address), port};
}

TEST(SessionTableTest, EachSessionIsFoundByItsIdAndItsPeerUntilItIsRemoved) {
  SessionTable table({.max_sessions = 16, .max_per_address = 8, .max_probes = 4});
  std::set<uint64_t> ids;
  for (uint16_t port = 1; port <= 8; ++port) {
    Session& s = table.Open(Peer("127.0.0.1", port), false);
    EXPECT_NE(s.id, 0u);
    EXPECT_TRUE(ids.insert(s.id).second) << "an id handed out twice";
  }
  ASSERT_EQ(table.size(), 8u);
  for (const uint64_t id : ids) {
    Session* s = table.Find(id);
    ASSERT_TRUE(s);
    EXPECT_EQ(table.FindByPeer(s->peer), s);
  }
  const uint64_t first = *ids.begin();
  const asio::ip::udp::endpoint peer = table.Find(first)->peer;
  EXPECT_EQ(table.Remove(first), -1);  // held no probe
  EXPECT_FALSE(table.Find(first));
  EXPECT_FALSE(table.FindByPeer(peer));
  EXPECT_EQ(table.Remove(first), -1);  // gone already: nothing
  EXPECT_EQ(table.size(), 7u);
}

TEST(SessionTableTest, OneAddressCannotTakeEverySession) {
  SessionTable table({.max_sessions = 16, .max_per_address = 8, .max_probes = 4});
  for (uint16_t port = 1; port <= 8; ++port) {
    ASSERT_EQ(table.CanOpen(asio::ip::make_address("127.0.0.1")), SessionTable::Refusal::kNone);
    table.Open(Peer("127.0.0.1", port), false);
  }
  EXPECT_EQ(table.CanOpen(asio::ip::make_address("127.0.0.1")),
            SessionTable::Refusal::kAddressFull);
  for (uint16_t port = 1; port <= 8; ++port) {
    ASSERT_EQ(table.CanOpen(asio::ip::make_address("127.0.0.2")), SessionTable::Refusal::kNone);
    table.Open(Peer("127.0.0.2", port), false);
  }
  EXPECT_EQ(table.CanOpen(asio::ip::make_address("127.0.0.3")), SessionTable::Refusal::kFull);
  // One leaves: its address may open one again.
  table.Remove(table.FindByPeer(Peer("127.0.0.1", 3))->id);
  EXPECT_EQ(table.CanOpen(asio::ip::make_address("127.0.0.1")), SessionTable::Refusal::kNone);
}

TEST(SessionTableTest, ProbeSlotsAreHandedOutOnceAndFreedByReleaseOrRemove) {
  SessionTable table({.max_sessions = 16, .max_per_address = 16, .max_probes = 3});
  std::set<int> slots;
  std::vector<uint64_t> ids;
  for (uint16_t port = 1; port <= 3; ++port) {
    ASSERT_TRUE(table.probe_free());
    Session& s = table.Open(Peer("127.0.0.1", port), true);
    ASSERT_GE(s.probe_slot, 0);
    ASSERT_LT(s.probe_slot, kMaxProbes);
    EXPECT_TRUE(slots.insert(s.probe_slot).second) << "a slot handed out twice";
    ids.push_back(s.id);
  }
  EXPECT_FALSE(table.probe_free());
  EXPECT_EQ(table.probes_held(), 3);
  // A session without a probe still opens.
  EXPECT_EQ(table.Open(Peer("127.0.0.1", 9), false).probe_slot, -1);
  // A session that stops sending poses gives its probe up and keeps its session.
  Session* idle = table.Find(ids[1]);
  const int freed = idle->probe_slot;
  EXPECT_EQ(table.ReleaseProbe(idle), freed);
  EXPECT_EQ(idle->probe_slot, -1);
  EXPECT_EQ(table.ReleaseProbe(idle), -1);
  EXPECT_TRUE(table.probe_free());
  EXPECT_EQ(table.Open(Peer("127.0.0.1", 10), true).probe_slot, freed);
  // Removing a session frees its slot.
  const int held = table.Find(ids[0])->probe_slot;
  EXPECT_EQ(table.Remove(ids[0]), held);
  EXPECT_EQ(table.probes_held(), 2);
}

TEST(SessionTableTest, NoMoreProbesThanTheSimulationHasSlots) {
  SessionTable table({.max_sessions = 64, .max_per_address = 64, .max_probes = 100});
  for (uint16_t port = 1; port <= 2 * kMaxProbes; ++port) table.Open(Peer("127.0.0.1", port), true);
  EXPECT_EQ(table.probes_held(), kMaxProbes);
  EXPECT_FALSE(table.probe_free());
}

}  // namespace
}  // namespace hapfem::server
