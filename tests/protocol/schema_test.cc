// The schema as flatc compiles it: datagrams build, verify and fit the size budget. The codec
// proper (decode gate, plain structs, chunking) is tested in its own files.

#include <gtest/gtest.h>

#include <cstring>

#include "protocol/datagram_gate.h"

namespace hapfem::wire {
namespace {

flatbuffers::Offset<Envelope> MakeTestEnvelope(flatbuffers::FlatBufferBuilder& b, Channel channel) {
  return CreateEnvelope(b, kProtocolVersion, 0x1234'5678'9abc'def0ULL, channel, 42, 1'000'000'000LL,
                        Channel::Probe, 41, 999'000'000LL, 250'000LL, 7);
}

bool Verifies(const flatbuffers::FlatBufferBuilder& b) {
  GateError error = GateError::kNone;
  return OpenDatagram({b.GetBufferPointer(), b.GetSize()}, &error) != nullptr;
}

TEST(SchemaTest, HelloDatagramBuildsVerifiesAndReadsBack) {
  flatbuffers::FlatBufferBuilder b(kMaxDatagramBytes);
  const std::vector<StreamRate> streams = {{Stream::ContactModels, 1000.0f}, {Stream::Stats, 2.0f}};
  const DeviceLimits limits(3.3f, 400.0f, 2.0f);
  const auto hello = CreateHello(b, Role::Haptic, b.CreateString("touch-1"), &limits,
                                 b.CreateVectorOfStructs(streams));
  b.FinishSizePrefixed(
      CreateDatagram(b, MakeTestEnvelope(b, Channel::Control), Message::Hello, hello.Union()),
      kFileIdentifier);
  ASSERT_TRUE(Verifies(b));
  EXPECT_EQ(std::memcmp(b.GetBufferPointer() + 8, kFileIdentifier, 4), 0);
  EXPECT_LE(b.GetSize(), kMaxDatagramBytes);

  const Datagram* d = GetSizePrefixedDatagram(b.GetBufferPointer());
  EXPECT_EQ(d->envelope()->version(), kProtocolVersion);
  EXPECT_EQ(d->envelope()->sequence(), 42u);
  EXPECT_EQ(d->envelope()->echo_hold_ns(), 250'000);
  ASSERT_EQ(d->message_type(), Message::Hello);
  const Hello* h = d->message_as_Hello();
  EXPECT_EQ(h->role(), Role::Haptic);
  EXPECT_EQ(h->client_name()->str(), "touch-1");
  EXPECT_FLOAT_EQ(h->device_limits()->max_force_n(), 3.3f);
  ASSERT_EQ(h->streams()->size(), 2u);
  EXPECT_EQ(h->streams()->Get(0)->stream(), Stream::ContactModels);
}

TEST(SchemaTest, FullContactModelFitsOneDatagram) {
  // The largest per-tick message: four contacts with their compliances.
  flatbuffers::FlatBufferBuilder b(kMaxDatagramBytes);
  const Pose pose(Vec3(0.1f, 0.2f, 0.3f), Quat(1, 0, 0, 0));
  const Vec3 force(0, 0, 1.5f), torque(0, 0, 0);
  Mat3 stiffness;
  std::vector<Contact> contacts(4);
  const auto model = CreateContactModel(b, 0, 41, &pose, &force, &torque, &stiffness,
                                        b.CreateVectorOfStructs(contacts), 0.005f, 3'000'000,
                                        ContactFlags::InContact, 123456);
  b.FinishSizePrefixed(CreateDatagram(b, MakeTestEnvelope(b, Channel::Contact),
                                      Message::ContactModel, model.Union()),
                       kFileIdentifier);
  ASSERT_TRUE(Verifies(b));
  std::printf("  contact model with 4 contacts: %u bytes\n", b.GetSize());
  EXPECT_LE(b.GetSize(), kMaxDatagramBytes);
}

// Vertices of one frame chunk that fit a datagram with the given encoding.
int VerticesPerChunk(VertexEncoding encoding) {
  int fits = 0;
  for (int count = 1; count < 1000; ++count) {
    flatbuffers::FlatBufferBuilder b(kMaxDatagramBytes);
    const Bounds bounds(Vec3(-1, -1, -1), Vec3(1, 1, 1));
    flatbuffers::Offset<flatbuffers::Vector<float>> floats;
    flatbuffers::Offset<flatbuffers::Vector<uint16_t>> quantized;
    if (encoding == VertexEncoding::Float32) {
      floats = b.CreateVector(std::vector<float>(3 * count, 0.5f));
    } else {
      quantized = b.CreateVector(std::vector<uint16_t>(3 * count, 40000));
    }
    const auto chunk =
        CreateVertexFrameChunk(b, 1, 1, 77, 123456, 20000 - count, static_cast<uint16_t>(count),
                               150, 151, encoding, &bounds, floats, quantized);
    b.FinishSizePrefixed(CreateDatagram(b, MakeTestEnvelope(b, Channel::Frames),
                                        Message::VertexFrameChunk, chunk.Union()),
                         kFileIdentifier);
    if (b.GetSize() > kMaxDatagramBytes) break;
    EXPECT_TRUE(Verifies(b));
    fits = count;
  }
  return fits;
}

TEST(SchemaTest, VertexFrameChunksCarryEnoughVertices) {
  const int f32 = VerticesPerChunk(VertexEncoding::Float32);
  const int q16 = VerticesPerChunk(VertexEncoding::Quantized16);
  std::printf("  vertices per 1200-byte chunk: %d float, %d quantized\n", f32, q16);
  EXPECT_GE(f32, 80);   // 20,000 vertices in <= 250 chunks
  EXPECT_GE(q16, 160);  // about twice as many
}

}  // namespace
}  // namespace hapfem::wire
