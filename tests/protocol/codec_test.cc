#include "protocol/codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../solver/allocation_counter.h"
#include "random_messages.h"

namespace hapfem::protocol {
namespace {

namespace w = wire;

std::vector<uint8_t> Copy(std::span<const uint8_t> bytes) { return {bytes.begin(), bytes.end()}; }

constexpr size_t kTypes = std::variant_size_v<Message>;

TEST(CodecTest, EveryMessageTypeRoundTrips) {
  // Decoding and encoding again gives the same bytes: every field survived.
  RandomMessages random(20261214);
  Encoder encoder;
  for (size_t type = 0; type < kTypes; ++type) {
    for (int trial = 0; trial < 300; ++trial) {
      const Datagram original = random.Make(type);
      const std::vector<uint8_t> bytes = Copy(encoder.Encode(original));
      ASSERT_FALSE(bytes.empty()) << "type " << type << " trial " << trial << " too large";
      Datagram decoded;
      const DecodeResult result = Decode(bytes, &decoded);
      ASSERT_TRUE(result.ok()) << "type " << type << " trial " << trial << ": " << result.reason()
                               << " " << (result.bad_field ? result.bad_field : "");
      EXPECT_EQ(decoded.message.index(), type);
      EXPECT_TRUE(decoded.envelope == original.envelope);
      EXPECT_EQ(Copy(encoder.Encode(decoded)), bytes) << "type " << type << " trial " << trial;
    }
  }
}

TEST(CodecTest, EveryTruncationOfEveryMessageIsRejected) {
  RandomMessages random(7);
  Encoder encoder;
  Datagram out;
  for (size_t type = 0; type < kTypes; ++type) {
    const std::vector<uint8_t> bytes = Copy(encoder.Encode(random.Make(type)));
    for (size_t n = 0; n < bytes.size(); ++n) {
      const DecodeResult r = Decode(std::span(bytes.data(), n), &out);
      EXPECT_FALSE(r.ok()) << "type " << type << " cut at " << n;
      EXPECT_EQ(r.gate, n < 12 ? w::GateError::kTooShort : w::GateError::kSizeMismatch);
    }
  }
}

// Decodes a probe pose whose fields were set by `edit`, returning the bad field.
template <typename Edit>
std::string ProbePoseError(Edit edit) {
  ProbePose pose{0, w::Pose(w::Vec3(0.1f, 0, 0), w::Quat(1, 0, 0, 0)), {}, {}, 0};
  edit(&pose);
  Encoder encoder;
  Datagram out;
  const DecodeResult r = Decode(encoder.Encode({{}, pose}), &out);
  return r.ok() ? "ok" : (r.bad_field ? r.bad_field : r.reason());
}

TEST(CodecTest, AProbePosePastItsBoundsIsRejectedAndOneAtThemTaken) {
  const float x = kMaxProbePositionM, v = kMaxProbeSpeedMPerS, spin = kMaxProbeAngularSpeedRadPerS;
  const w::Quat unit(1, 0, 0, 0);
  EXPECT_EQ(ProbePoseError([&](ProbePose* p) {
              p->pose = w::Pose(w::Vec3(x, -x, x), unit);
              p->linear_velocity_m_per_s = w::Vec3(-v, v, -v);
              p->angular_velocity_rad_per_s = w::Vec3(spin, -spin, spin);
            }),
            "ok");
  const float over = 1.001f;
  EXPECT_EQ(
      ProbePoseError([&](ProbePose* p) { p->pose = w::Pose(w::Vec3(0, 0, -x * over), unit); }),
      "probe_pose.pose");
  EXPECT_EQ(
      ProbePoseError([&](ProbePose* p) { p->linear_velocity_m_per_s = w::Vec3(v * over, 0, 0); }),
      "probe_pose.linear_velocity_m_per_s");
  EXPECT_EQ(ProbePoseError(
                [&](ProbePose* p) { p->angular_velocity_rad_per_s = w::Vec3(0, -spin * over, 0); }),
            "probe_pose.angular_velocity_rad_per_s");
}

TEST(CodecTest, NonFiniteNumbersAndBadQuaternionsAreRejectedByField) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(ProbePoseError([](ProbePose*) {}), "ok");
  EXPECT_EQ(ProbePoseError(
                [&](ProbePose* p) { p->pose = w::Pose(w::Vec3(nan, 0, 0), w::Quat(1, 0, 0, 0)); }),
            "probe_pose.pose");
  EXPECT_EQ(ProbePoseError([](ProbePose* p) { p->pose = w::Pose(w::Vec3(), w::Quat(0, 0, 0, 0)); }),
            "probe_pose.pose");
  EXPECT_EQ(
      ProbePoseError([](ProbePose* p) { p->pose = w::Pose(w::Vec3(), w::Quat(1.01f, 0, 0, 0)); }),
      "probe_pose.pose");
  EXPECT_EQ(ProbePoseError([&](ProbePose* p) { p->linear_velocity_m_per_s = w::Vec3(0, inf, 0); }),
            "probe_pose.linear_velocity_m_per_s");

  ContactModel model;
  model.pose = w::Pose(w::Vec3(), w::Quat(1, 0, 0, 0));
  model.force_n = w::Vec3(0, 0, nan);
  Encoder encoder;
  Datagram out;
  DecodeResult r = Decode(encoder.Encode({{}, model}), &out);
  EXPECT_STREQ(r.bad_field, "contact_model.force_n");
  EXPECT_STREQ(r.reason(), "bad_value");
}

TEST(CodecTest, AWelcomesToolAndWorldAreCheckedByField) {
  const auto error = [](auto change) {
    Welcome w;
    w.session_id = 1;
    w.tick_rate_hz = 1000;
    w.tool = ToolGeometry{wire::ToolShape::Capsule, 0.005f, 0.08f};
    w.gravity_m_per_s2 = wire::Vec3(0, 0, -9.81f);
    w.up = wire::Vec3(0, 0, 1);
    change(&w);
    Encoder encoder;
    Datagram out;
    const DecodeResult r = Decode(encoder.Encode({{}, w}), &out);
    return std::string(r.ok() ? "ok" : r.bad_field);
  };
  EXPECT_EQ(error([](Welcome*) {}), "ok");
  EXPECT_EQ(error([](Welcome* w) { w->tool.reset(), w->gravity_m_per_s2.reset(), w->up.reset(); }),
            "ok");  // an older server's
  EXPECT_EQ(error([](Welcome* w) { w->tool->radius_m = 0; }), "welcome.tool.radius_m");
  EXPECT_EQ(error([](Welcome* w) { w->tool->length_m = -1; }), "welcome.tool.length_m");
  EXPECT_EQ(error([](Welcome* w) { w->tool->shape = static_cast<wire::ToolShape>(9); }),
            "welcome.tool.shape");
  EXPECT_EQ(error([](Welcome* w) { w->gravity_m_per_s2 = wire::Vec3(NAN, 0, 0); }),
            "welcome.gravity_m_per_s2");
  EXPECT_EQ(error([](Welcome* w) { w->up = wire::Vec3(0, 0, 2); }), "welcome.up");
  // A visual surface comes with a layout that carries it, and only then.
  EXPECT_EQ(error([](Welcome* w) {
              w->object.frame_layout = wire::FrameLayout::BoundNodes;
              w->object.visual_vertex_count = 2562;
            }),
            "ok");
  EXPECT_EQ(error([](Welcome* w) { w->object.visual_vertex_count = 2562; }),
            "welcome.object.visual_vertex_count");
  EXPECT_EQ(error([](Welcome* w) { w->object.frame_layout = wire::FrameLayout::VisualVertices; }),
            "welcome.object.visual_vertex_count");
  EXPECT_EQ(error([](Welcome* w) {
              w->object.frame_layout = static_cast<wire::FrameLayout>(7);
              w->object.visual_vertex_count = 1;
            }),
            "welcome.object.frame_layout");
}

TEST(CodecTest, OversizedCountsAndInconsistentChunksAreRejected) {
  // Built with the generated API, past what the plain structs can hold.
  flatbuffers::FlatBufferBuilder b;
  const auto finish = [&b](w::Message type, flatbuffers::Offset<void> message) {
    b.FinishSizePrefixed(
        w::CreateDatagram(b, w::CreateEnvelope(b, w::kProtocolVersion), type, message),
        w::kFileIdentifier);
    Datagram out;
    const DecodeResult r = Decode({b.GetBufferPointer(), b.GetSize()}, &out);
    return std::string(r.bad_field ? r.bad_field : r.reason());
  };
  const w::Pose pose(w::Vec3(), w::Quat(1, 0, 0, 0));
  std::vector<w::Contact> five(kMaxContacts + 1);
  EXPECT_EQ(
      finish(w::Message::ContactModel, w::CreateContactModel(b, 0, 0, &pose, nullptr, nullptr,
                                                             nullptr, b.CreateVectorOfStructs(five))
                                           .Union()),
      "contact_model.contacts");
  b.Clear();
  std::vector<w::StreamRate> nine(kMaxStreams + 1);
  EXPECT_EQ(
      finish(w::Message::Subscribe, w::CreateSubscribe(b, b.CreateVectorOfStructs(nine)).Union()),
      "subscribe.streams");
  b.Clear();
  // count says 10 vertices, the array holds 9.
  EXPECT_EQ(finish(w::Message::VertexFrameChunk,
                   w::CreateVertexFrameChunk(b, 1, 1, 1, 1, 0, 10, 0, 1, w::VertexEncoding::Float32,
                                             nullptr, b.CreateVector(std::vector<float>(27, 0.0f)))
                       .Union()),
            "vertex_frame_chunk.positions_m");
  b.Clear();
  EXPECT_EQ(finish(w::Message::VertexFrameChunk,
                   w::CreateVertexFrameChunk(b, 1, 1, 1, 1, 0, 0, 3, 3).Union()),
            "vertex_frame_chunk.chunk_index");
  b.Clear();
  EXPECT_EQ(
      finish(w::Message::Goodbye, w::CreateGoodbye(b, static_cast<w::GoodbyeReason>(99)).Union()),
      "goodbye.reason");
  b.Clear();
  EXPECT_EQ(finish(w::Message::Challenge,
                   w::CreateChallenge(b, b.CreateVector(std::vector<uint8_t>(5))).Union()),
            "challenge.cookie");
}

TEST(CodecTest, EncodeAndDecodeAllocateNothingAfterWarmUp) {
  RandomMessages random(99);
  std::vector<Datagram> datagrams;
  for (size_t type = 0; type < kTypes; ++type) datagrams.push_back(random.Make(type));
  Encoder encoder;
  Datagram out;
  for (const Datagram& d : datagrams) Decode(encoder.Encode(d), &out);  // warm-up
  const testing::AllocationScope scope;
  for (int round = 0; round < 10; ++round)
    for (const Datagram& d : datagrams) ASSERT_TRUE(Decode(encoder.Encode(d), &out).ok());
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace hapfem::protocol
