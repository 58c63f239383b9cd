#include "protocol/codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../solver/allocation_counter.h"

namespace hapfem::protocol {
namespace {

namespace w = wire;

// Random valid values of every message type (fixed seed: the same cases every run).
class RandomMessages {
 public:
  explicit RandomMessages(uint32_t seed) : rng_(seed) {}

  Datagram Make(size_t type) {
    Datagram d;
    d.envelope = {w::kProtocolVersion,
                  rng_(),
                  Pick<w::Channel>(),
                  static_cast<uint32_t>(rng_()),
                  static_cast<int64_t>(rng_()) << 20,
                  Pick<w::Channel>(),
                  static_cast<uint32_t>(rng_()),
                  static_cast<int64_t>(rng_()) << 20,
                  static_cast<int64_t>(rng_() % 1'000'000),
                  static_cast<uint32_t>(rng_())};
    d.message = MakeMessage(type);
    return d;
  }

 private:
  template <typename E>
  E Pick() {
    return static_cast<E>(rng_() % (static_cast<uint32_t>(E::MAX) + 1));
  }
  float Real(float lo = -10.0f, float hi = 10.0f) {
    return std::uniform_real_distribution<float>(lo, hi)(rng_);
  }
  size_t Count(size_t max) { return rng_() % (max + 1); }
  w::Vec3 Vector() { return w::Vec3(Real(), Real(), Real()); }
  w::Quat Orientation() {
    float q[4] = {Real(-1, 1), Real(-1, 1), Real(-1, 1), Real(-1, 1)};
    const float n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) + 1e-6f;
    return w::Quat(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
  }
  w::Pose PoseValue() { return w::Pose(Vector(), Orientation()); }
  w::Mat3 Matrix() {
    std::array<float, 9> m;
    for (float& v : m) v = Real();
    return w::Mat3(flatbuffers::span<const float, 9>(m));
  }
  w::Bounds BoundsValue() {
    const w::Vec3 lo = Vector();
    return w::Bounds(lo, w::Vec3(lo.x() + Real(0, 1), lo.y() + Real(0, 1), lo.z() + Real(0, 1)));
  }
  template <size_t N>
  BoundedString<N> Text(size_t max) {
    std::string s(Count(max), 'a');
    for (char& c : s) c = static_cast<char>('a' + rng_() % 26);
    BoundedString<N> out;
    out.Assign(s);
    return out;
  }
  template <size_t N>
  BoundedVector<w::StreamRate, N> Streams() {
    BoundedVector<w::StreamRate, N> v;
    for (size_t i = Count(N); i > 0; --i)
      v.PushBack(w::StreamRate(Pick<w::Stream>(), Real(0, 1000)));
    return v;
  }
  BoundedVector<uint8_t, kCookieBytes> Cookie() {
    BoundedVector<uint8_t, kCookieBytes> c;
    for (size_t i = 0; i < kCookieBytes; ++i) c.PushBack(static_cast<uint8_t>(rng_()));
    return c;
  }
  Hello HelloValue() {
    Hello h;
    h.role = Pick<w::Role>();
    h.client_name = Text<kMaxNameBytes>(kMaxNameBytes);
    h.device_limits = w::DeviceLimits(Real(0, 12), Real(0, 5000), Real(0, 10));
    h.streams = Streams<kMaxStreams>();
    h.padding_bytes = Count(400);
    return h;
  }

  Message MakeMessage(size_t type) {
    switch (type) {
      case 0:
        return HelloValue();
      case 1:
        return Challenge{Cookie(), static_cast<uint32_t>(rng_())};
      case 2:
        return Connect{Cookie(), HelloValue()};
      case 3: {
        Welcome m;
        m.session_id = rng_() | 1;
        m.tick_rate_hz = Real(1, 2000);
        m.granted = Streams<kMaxStreams>();
        m.object = {static_cast<uint32_t>(rng_()), static_cast<uint32_t>(rng_()),
                    static_cast<uint32_t>(rng_()), static_cast<uint32_t>(rng_()),
                    static_cast<uint32_t>(rng_()), BoundsValue()};
        m.ping_interval_ms = 1000;
        m.warn_after_ms = 3000;
        m.drop_after_ms = 10000;
        m.server_name = Text<kMaxNameBytes>(kMaxNameBytes);
        return m;
      }
      case 4:
        return Reject{Pick<w::RejectReason>(), Text<kMaxDetailBytes>(kMaxDetailBytes), 1, 1};
      case 5:
        return Subscribe{Streams<kMaxStreams>()};
      case 6:
        return MeshRequest{static_cast<uint32_t>(rng_()), Pick<w::MeshPart>()};
      case 7: {
        MeshChunk m;
        m.object_id = 3;
        m.mesh_version = 9;
        m.part = Pick<w::MeshPart>();
        m.count = static_cast<uint16_t>(Count(80));
        m.first_index = static_cast<uint32_t>(Count(100000));
        m.total_count = m.first_index + m.count + static_cast<uint32_t>(Count(10));
        m.chunk_count = static_cast<uint16_t>(1 + Count(500));
        m.chunk_index = static_cast<uint16_t>(rng_() % m.chunk_count);
        for (int i = 0; i < 3 * m.count; ++i) {
          if (m.part == w::MeshPart::RestPositions) m.positions_m.PushBack(Real());
          if (m.part == w::MeshPart::Triangles) m.indices.PushBack(static_cast<uint32_t>(rng_()));
        }
        return m;
      }
      case 8: {
        MissingChunks m{static_cast<uint32_t>(rng_()), 2, Pick<w::MeshPart>(), {}};
        for (size_t i = Count(200); i > 0; --i)
          m.chunk_indices.PushBack(static_cast<uint16_t>(rng_()));
        return m;
      }
      case 9:
        return ProbePose{static_cast<uint8_t>(rng_()), PoseValue(), Vector(), Vector(),
                         static_cast<uint32_t>(rng_() & 15)};
      case 10: {
        ContactModel m;
        m.probe_id = static_cast<uint8_t>(rng_());
        m.pose_sequence = static_cast<uint32_t>(rng_());
        m.pose = PoseValue();
        m.force_n = Vector();
        m.torque_n_m = Vector();
        m.stiffness_n_per_m = Matrix();
        for (size_t i = Count(kMaxContacts); i > 0; --i)
          m.contacts.PushBack(w::Contact(Vector(), Vector(), Real(), Matrix()));
        m.validity_radius_m = Real(0, 0.01f);
        m.valid_for_ns = 3'000'000;
        m.flags = static_cast<uint32_t>(rng_() & 31);
        m.sim_tick = rng_();
        return m;
      }
      case 11:
        return ProxyState{static_cast<uint8_t>(rng_()), PoseValue(), Vector(), (rng_() & 1) != 0,
                          rng_()};
      case 12: {
        VertexFrameChunk m;
        m.object_id = 1;
        m.mesh_version = 2;
        m.frame_id = static_cast<uint32_t>(rng_());
        m.sim_tick = rng_();
        m.first_vertex = static_cast<uint32_t>(Count(20000));
        m.encoding = Pick<w::VertexEncoding>();
        const bool q = m.encoding == w::VertexEncoding::Quantized16;
        m.count = static_cast<uint16_t>(Count(q ? 160 : 80));
        m.chunk_count = static_cast<uint16_t>(1 + Count(300));
        m.chunk_index = static_cast<uint16_t>(rng_() % m.chunk_count);
        m.bounds = BoundsValue();
        for (int i = 0; i < 3 * m.count; ++i) {
          if (q) m.quantized.PushBack(static_cast<uint16_t>(rng_()));
          if (!q) m.positions_m.PushBack(Real());
        }
        return m;
      }
      case 13:
        return Stats{rng_(),
                     Real(0, 1),
                     Real(0, 2),
                     Real(0, 5),
                     rng_(),
                     rng_(),
                     static_cast<uint16_t>(rng_()),
                     rng_(),
                     rng_(),
                     rng_()};
      case 14:
        return Command{static_cast<uint32_t>(rng_()), Pick<w::CommandKind>(),
                       Text<kMaxNameBytes>(kMaxNameBytes)};
      case 15:
        return CommandResult{static_cast<uint32_t>(rng_()), Pick<w::ErrorCode>(),
                             Text<kMaxDetailBytes>(kMaxDetailBytes)};
      case 16:
        return Ping{};
      case 17:
        return Pong{static_cast<uint32_t>(rng_())};
      case 18:
        return Goodbye{Pick<w::GoodbyeReason>()};
      default:
        return Error{Pick<w::ErrorCode>(), Text<kMaxDetailBytes>(kMaxDetailBytes),
                     Pick<w::Channel>(), static_cast<uint32_t>(rng_())};
    }
  }

  std::mt19937_64 rng_;
};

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
