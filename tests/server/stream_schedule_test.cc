#include "server/stream_schedule.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace hapfem::server {
namespace {

constexpr int64_t kMs = 1'000'000;

// How many times `stream` is due when the network thread serves every `service_ns` for
// `duration_ns` of simulated time.
int CountDue(StreamSchedule* schedule, wire::Stream stream, int64_t service_ns,
             int64_t duration_ns) {
  int due = 0;
  for (int64_t t = 0; t < duration_ns; t += service_ns) due += schedule->TakeDue(stream, t);
  return due;
}

TEST(StreamScheduleTest, EachStreamGoesAtItsRateWhenServedEveryTick) {
  StreamSchedule s;
  s.Start(
      {.contact_models_hz = 1000, .proxy_states_hz = 60, .vertex_frames_hz = 120, .stats_hz = 10},
      0);
  // Over 10 s served every 1 ms: one per period (the first at the start).
  EXPECT_EQ(CountDue(&s, wire::Stream::VertexFrames, kMs, 10'000 * kMs), 1200);
  s.Start(s.grants(), 0);
  EXPECT_EQ(CountDue(&s, wire::Stream::ProxyStates, kMs, 10'000 * kMs), 600);
  s.Start(s.grants(), 0);
  EXPECT_EQ(CountDue(&s, wire::Stream::Stats, kMs, 10'000 * kMs), 100);
  // Contact models go with every tick.
  EXPECT_EQ(CountDue(&s, wire::Stream::ContactModels, kMs, 1'000 * kMs), 1000);
}

TEST(StreamScheduleTest, ALateThreadSendsNoBurst) {
  StreamSchedule s;
  s.Start({.vertex_frames_hz = 100}, 0);  // due every 10 ms
  ASSERT_TRUE(s.TakeDue(wire::Stream::VertexFrames, 0));
  ASSERT_FALSE(s.TakeDue(wire::Stream::VertexFrames, 9 * kMs));
  // Up to a period late: the schedule keeps its phase.
  ASSERT_TRUE(s.TakeDue(wire::Stream::VertexFrames, 14 * kMs));
  ASSERT_TRUE(s.TakeDue(wire::Stream::VertexFrames, 20 * kMs));
  // The thread stalls for 75 ms: one frame at 95 ms, none of the seven it missed, and the
  // next a period later.
  EXPECT_TRUE(s.TakeDue(wire::Stream::VertexFrames, 95 * kMs));
  for (int64_t t = 96; t < 105; ++t) EXPECT_FALSE(s.TakeDue(wire::Stream::VertexFrames, t * kMs));
  EXPECT_TRUE(s.TakeDue(wire::Stream::VertexFrames, 105 * kMs));
}

TEST(StreamScheduleTest, ServedEveryFourMillisecondsARateStaysWithinOnePerService) {
  // A 1 kHz grant on a thread that wakes every 4 ms (this VM's worst): one per service.
  StreamSchedule s;
  s.Start({.vertex_frames_hz = 1000}, 0);
  EXPECT_EQ(CountDue(&s, wire::Stream::VertexFrames, 4 * kMs, 1'000 * kMs), 250);
}

TEST(StreamScheduleTest, ARegrantKeepsTheDueTimesAndAZeroRateStopsTheStream) {
  StreamSchedule s;
  s.Start({.stats_hz = 1}, 0);
  ASSERT_TRUE(s.TakeDue(wire::Stream::Stats, 0));
  s.Regrant({.stats_hz = 10});
  EXPECT_FALSE(s.TakeDue(wire::Stream::Stats, 500 * kMs));  // still due at 1 s
  EXPECT_TRUE(s.TakeDue(wire::Stream::Stats, 1'000 * kMs));
  EXPECT_TRUE(s.TakeDue(wire::Stream::Stats, 1'100 * kMs));  // now every 100 ms
  s.Regrant({});
  EXPECT_FALSE(s.TakeDue(wire::Stream::Stats, 10'000 * kMs));
  EXPECT_FALSE(s.TakeDue(wire::Stream::ContactModels, 10'000 * kMs));
}

TEST(GrantStreamsTest, EveryRateIsGrantedInsideTheCapsOrNotAtAll) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float max = std::numeric_limits<float>::max();
  for (const float asked :
       {-1.0f, 0.0f, 1e-10f, 0.01f, 0.5f, 60.0f, 120.0f, 121.0f, 1e6f, max, inf, nan}) {
    const std::vector<wire::StreamRate> wanted = {
        wire::StreamRate(wire::Stream::VertexFrames, asked),
        wire::StreamRate(wire::Stream::ProxyStates, asked),
        wire::StreamRate(wire::Stream::Stats, asked)};
    const StreamGrants g = GrantStreams(wire::Role::Viewer, wanted, 1000, 120);
    const bool rate = std::isfinite(asked) && asked > 0;
    const float expected = rate ? std::min(std::max(asked, wire::kSlowestStreamHz), 120.0f) : 0;
    EXPECT_EQ(g.vertex_frames_hz, expected) << asked;
    EXPECT_EQ(g.proxy_states_hz, expected) << asked;
    EXPECT_EQ(g.stats_hz, rate ? std::min(std::max(asked, wire::kSlowestStreamHz), 10.0f) : 0)
        << asked;
    EXPECT_EQ(g.contact_models_hz, 0) << "a viewer gets no contact models";
    // Whatever is granted is served without overflow: at most one per 1 ms service.
    StreamSchedule s;
    s.Start(g, 0);
    EXPECT_LE(CountDue(&s, wire::Stream::VertexFrames, kMs, 1'000 * kMs), 120) << asked;
  }
}

TEST(GrantStreamsTest, ContactModelsGoToHapticSessionsAndToLoadTestsThatAsk) {
  const std::vector<wire::StreamRate> models = {wire::StreamRate(wire::Stream::ContactModels, 5)};
  EXPECT_EQ(GrantStreams(wire::Role::Haptic, {}, 1000, 120).contact_models_hz, 1000);
  EXPECT_EQ(GrantStreams(wire::Role::LoadTest, models, 1000, 120).contact_models_hz, 1000);
  EXPECT_EQ(GrantStreams(wire::Role::LoadTest, {}, 1000, 120).contact_models_hz, 0);
  EXPECT_EQ(GrantStreams(wire::Role::Viewer, models, 1000, 120).contact_models_hz, 0);
  EXPECT_EQ(GrantStreams(wire::Role::Observer, models, 1000, 120).contact_models_hz, 0);
  // Frames only to viewers and load tests.
  const std::vector<wire::StreamRate> frames = {wire::StreamRate(wire::Stream::VertexFrames, 60)};
  EXPECT_EQ(GrantStreams(wire::Role::Haptic, frames, 1000, 120).vertex_frames_hz, 0);
  EXPECT_EQ(GrantStreams(wire::Role::LoadTest, frames, 1000, 120).vertex_frames_hz, 60);
}

}  // namespace
}  // namespace hapfem::server
