#include "server/triple_buffer.h"

#include <array>
#include <memory>
#include <thread>

#include <gtest/gtest.h>

#include "server/spsc_queue.h"

namespace hapfem::server {
namespace {

struct Wide {
  std::array<int64_t, 32> words{};  // all equal in a consistent value
};

TEST(TripleBufferTest, ReaderSeesWholeValuesInOrderWhileTheWriterRuns) {
  TripleBuffer<Wide> buffer;
  constexpr int64_t kValues = 200'000;
  std::thread writer([&] {
    for (int64_t v = 1; v <= kValues; ++v) {
      buffer.write_slot().words.fill(v);
      buffer.Publish();
    }
  });
  int64_t last = 0, torn = 0, backwards = 0;
  while (last < kValues) {
    if (!buffer.Update()) continue;
    const Wide& w = buffer.read_slot();
    for (int64_t word : w.words) torn += word != w.words[0];
    backwards += w.words[0] <= last;
    last = w.words[0];
  }
  writer.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_FALSE(buffer.Update());  // nothing newer than the last value
}

TEST(TripleBufferTest, UpdateReportsOnlyNewValues) {
  TripleBuffer<int> buffer(7);
  EXPECT_FALSE(buffer.Update());
  EXPECT_EQ(buffer.read_slot(), 7);
  buffer.write_slot() = 1;
  buffer.Publish();
  buffer.write_slot() = 2;
  buffer.Publish();  // newest wins: 1 is never read
  EXPECT_TRUE(buffer.Update());
  EXPECT_EQ(buffer.read_slot(), 2);
  EXPECT_FALSE(buffer.Update());
}

TEST(SpscQueueTest, FullQueueRefusesAndOrderIsKept) {
  SpscQueue<int, 4> queue;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(queue.TryPush(i));
  EXPECT_FALSE(queue.TryPush(99));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(queue.TryPop(), i);
  EXPECT_EQ(queue.TryPop(), std::nullopt);
}

TEST(SpscQueueTest, EveryValueArrivesOnceAcrossThreads) {
  SpscQueue<int64_t, 64> queue;
  constexpr int64_t kValues = 100'000;
  std::thread producer([&] {
    for (int64_t v = 0; v < kValues;)
      if (queue.TryPush(v)) ++v;
  });
  int64_t expected = 0;
  while (expected < kValues) {
    if (std::optional<int64_t> v = queue.TryPop()) {
      ASSERT_EQ(*v, expected);
      ++expected;
    }
  }
  producer.join();
}

TEST(SpscQueueTest, OwnershipMovesThroughAndARefusedValueStaysWithTheProducer) {
  SpscQueue<std::unique_ptr<int>, 2> queue;
  auto first = std::make_unique<int>(1), second = std::make_unique<int>(2);
  auto third = std::make_unique<int>(3);
  EXPECT_TRUE(queue.TryPush(std::move(first)));
  EXPECT_TRUE(queue.TryPush(std::move(second)));
  EXPECT_FALSE(first);
  EXPECT_FALSE(queue.TryPush(std::move(third)));  // full
  ASSERT_TRUE(third);
  EXPECT_EQ(*third, 3);
  std::optional<std::unique_ptr<int>> out = queue.TryPop();
  ASSERT_TRUE(out && *out);
  EXPECT_EQ(**out, 1);
  EXPECT_TRUE(queue.TryPush(std::move(third)));
  EXPECT_EQ(*queue.TryPop().value(), 2);
  EXPECT_EQ(*queue.TryPop().value(), 3);
  EXPECT_EQ(queue.TryPop(), std::nullopt);
}

}  // namespace
}  // namespace hapfem::server
