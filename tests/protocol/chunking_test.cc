#include "protocol/chunking.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "protocol/codec.h"

namespace hapfem::protocol {
namespace {

namespace w = wire;

// Positions of frame f: every vertex moves with f, so each frame is told apart.
std::vector<float> FramePositions(int vertices, uint32_t frame) {
  std::vector<float> p(3 * vertices);
  for (int v = 0; v < vertices; ++v)
    for (int d = 0; d < 3; ++d) p[3 * v + d] = 0.001f * v * (d + 1) + 0.01f * frame;
  return p;
}

const w::Bounds kBox(w::Vec3(-1, -1, -1), w::Vec3(30, 60, 90));

// Every chunk goes through the codec: it fits a datagram and decodes to what was sent.
template <typename Chunk>
Chunk ThroughTheWire(const Chunk& chunk, Encoder* encoder) {
  const std::span<const uint8_t> bytes = encoder->Encode({{}, chunk});
  EXPECT_FALSE(bytes.empty()) << "chunk larger than a datagram";
  Datagram decoded;
  EXPECT_TRUE(Decode(bytes, &decoded).ok());
  return std::get<Chunk>(decoded.message);
}

// A lossy network: drops, duplicates and reorders (fixed seed).
template <typename T>
std::vector<T> Network(std::vector<T> sent, double loss, double duplication, size_t window,
                       std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<T> out;
  for (const T& item : sent) {
    if (u(*rng) < loss) continue;
    out.push_back(item);
    if (u(*rng) < duplication) out.push_back(item);
  }
  // Reordering within a window.
  for (size_t i = 0; i + 1 < out.size(); ++i)
    std::swap(out[i], out[std::min(out.size() - 1, i + (*rng)() % window)]);
  return out;
}

TEST(ChunkingTest, QuantizationErrorIsHalfAStep) {
  for (float x : {-1.0f, 0.0f, 3.3f, 29.99f, 30.0f}) {
    const float back = Dequantize(Quantize(x, -1, 30), -1, 30);
    EXPECT_NEAR(back, x, 0.5f * 31.0f / 65535 + 1e-6f);
  }
  EXPECT_EQ(Quantize(-5, -1, 30), 0);  // clamped into the box
  EXPECT_EQ(Quantize(50, -1, 30), 65535);
}

TEST(ChunkingTest, TwentyThousandVertexFramesSurviveLossDuplicationAndReordering) {
  constexpr int kVertices = 20000;
  constexpr int kFrames = 6;
  std::mt19937 rng(5);
  Encoder encoder;
  for (w::VertexEncoding encoding : {w::VertexEncoding::Float32, w::VertexEncoding::Quantized16}) {
    const int chunks = ChunkCount(kVertices, VerticesPerChunk(encoding));
    std::vector<VertexFrameChunk> sent;
    for (uint32_t frame = 1; frame <= kFrames; ++frame) {
      const std::vector<float> positions = FramePositions(kVertices, frame);
      for (int i = 0; i < chunks; ++i) {
        VertexFrameChunk c;
        c.object_id = 1;
        c.mesh_version = 1;
        c.frame_id = frame;
        FillVertexFrameChunk(positions, encoding, kBox, i, &c);
        sent.push_back(ThroughTheWire(c, &encoder));
      }
    }
    VertexFrameAssembler assembler(kVertices);
    // Reordered across frame boundaries, so chunks of older frames arrive late.
    const std::vector<VertexFrameChunk> received = Network(sent, 0.1, 0.1, 2 * chunks, &rng);
    // Expected: each range holds the newest frame of which its chunk arrived.
    std::vector<uint32_t> newest_of_chunk(chunks, 0);
    int duplicates = 0, stale = 0;
    for (const VertexFrameChunk& c : received) {
      const ChunkResult r = assembler.Apply(c);
      EXPECT_NE(r, ChunkResult::kMismatch);
      duplicates += r == ChunkResult::kDuplicate;
      stale += r == ChunkResult::kStale;
      newest_of_chunk[c.chunk_index] = std::max(newest_of_chunk[c.chunk_index], c.frame_id);
    }
    const float tolerance = encoding == w::VertexEncoding::Float32 ? 0.0f : 91.0f / 65535;
    for (int i = 0; i < chunks; ++i) {
      if (newest_of_chunk[i] == 0) continue;  // lost in every frame
      const std::vector<float> expected = FramePositions(kVertices, newest_of_chunk[i]);
      const int per = VerticesPerChunk(encoding);
      for (int v = i * per; v < std::min(kVertices, (i + 1) * per); ++v)
        for (int d = 0; d < 3; ++d)
          ASSERT_NEAR(assembler.positions()[3 * v + d], expected[3 * v + d], tolerance)
              << "chunk " << i << " vertex " << v;
    }
    EXPECT_EQ(assembler.newest_frame(), static_cast<uint32_t>(kFrames));
    EXPECT_GT(duplicates, 0);
    EXPECT_GT(stale, 0);  // reordered chunks of older frames did not overwrite newer ones
    // With 10% loss no frame arrived whole: frames were replaced by newer ones while incomplete.
    EXPECT_FALSE(assembler.newest_complete());
    EXPECT_GE(assembler.incomplete_frames_replaced(), 1u);
    EXPECT_LE(assembler.incomplete_frames_replaced(), static_cast<uint64_t>(kFrames - 1));
    EXPECT_EQ(assembler.positions().size(), 3u * kVertices);  // memory fixed at construction
  }
}

TEST(ChunkingTest, ForeignRangesAreMismatches) {
  VertexFrameAssembler assembler(100);
  VertexFrameChunk c;
  c.frame_id = 1;
  FillVertexFrameChunk(FramePositions(200, 1), w::VertexEncoding::Float32, kBox, 2, &c);
  EXPECT_EQ(assembler.Apply(c), ChunkResult::kMismatch);  // vertices 160..199 of a 100-vertex mesh
}

TEST(ChunkingTest, FortyThousandTriangleMeshCompletesBySelectiveRepeat) {
  constexpr int kTriangles = 40000;
  std::vector<uint32_t> triangles(3 * kTriangles);
  for (size_t i = 0; i < triangles.size(); ++i) triangles[i] = static_cast<uint32_t>(i * 7 % 20011);
  const int chunks = ChunkCount(kTriangles, ShapeOf(w::MeshPart::Triangles).per_chunk);
  Encoder encoder;
  std::vector<MeshChunk> sent;
  for (int i = 0; i < chunks; ++i) {
    MeshChunk c;
    c.object_id = 1;
    c.mesh_version = 3;
    FillMeshChunk(w::MeshPart::Triangles, {.indices = triangles}, i, &c);
    sent.push_back(ThroughTheWire(c, &encoder));
  }
  std::mt19937 rng(8);
  MeshPartAssembler assembler(1 << 20);
  int rounds = 0;
  std::vector<MeshChunk> to_send = sent;
  while (!assembler.complete() && rounds < 20) {
    for (const MeshChunk& c : Network(to_send, 0.2, 0.1, 16, &rng))
      EXPECT_NE(assembler.Apply(c), ChunkResult::kMismatch);
    BoundedVector<uint16_t, kMaxMissingChunks> missing;
    assembler.Missing(&missing);
    // The request itself fits a datagram.
    MissingChunks request{1, 3, w::MeshPart::Triangles, missing};
    ASSERT_FALSE(encoder.Encode({{}, request}).empty());
    to_send.clear();
    for (uint16_t i : missing) to_send.push_back(sent[i]);
    ++rounds;
  }
  ASSERT_TRUE(assembler.complete()) << rounds << " rounds";
  EXPECT_TRUE(std::equal(triangles.begin(), triangles.end(), assembler.indices().begin()));
  std::printf("  %d chunks, complete after %d rounds of selective repeat at 20%% loss\n", chunks,
              rounds);
  // A newer mesh version restarts; an older one is stale.
  MeshChunk newer = sent[0];
  newer.mesh_version = 4;
  EXPECT_EQ(assembler.Apply(newer), ChunkResult::kApplied);
  EXPECT_FALSE(assembler.complete());
  EXPECT_EQ(assembler.Apply(sent[1]), ChunkResult::kStale);
}

TEST(ChunkingTest, EveryMeshPartFitsADatagramAndComesBackWhole) {
  // The envelope at its largest (every field nonzero, wide values), as a sealed session sends.
  Envelope big;
  big.session_id = ~uint64_t{0};
  big.channel = w::Channel::Mesh;
  big.sequence = big.echo_sequence = big.control_ack = ~uint32_t{0};
  big.send_time_ns = big.echo_send_time_ns = big.echo_hold_ns = INT64_MAX;
  big.echo_channel = w::Channel::Frames;
  Encoder encoder;
  for (int p = 0; p < kMeshPartCount; ++p) {
    const w::MeshPart part = static_cast<w::MeshPart>(p);
    const MeshPartShape shape = ShapeOf(part);
    ASSERT_GT(shape.per_chunk, 0) << p;
    const int elements = 3 * shape.per_chunk + 7;  // three full chunks and a short one
    std::vector<float> positions(shape.positions * elements), values(shape.values * elements);
    std::vector<uint32_t> indices(shape.indices * elements);
    for (size_t i = 0; i < positions.size(); ++i) positions[i] = 1e-3f * i;
    for (size_t i = 0; i < values.size(); ++i) values[i] = -0.25f * i;
    for (size_t i = 0; i < indices.size(); ++i) indices[i] = 0xFFFFFF00u + i % 256;
    const MeshPartData data{positions, indices, values};
    ASSERT_EQ(ElementCount(part, data), elements);
    MeshPartAssembler assembler(elements);
    for (int i = 0; i < ChunkCount(elements, shape.per_chunk); ++i) {
      MeshChunk c;
      c.object_id = 1;
      c.mesh_version = ~uint32_t{0};
      FillMeshChunk(part, data, i, &c);
      const std::span<const uint8_t> bytes = encoder.Encode({big, c});
      ASSERT_FALSE(bytes.empty()) << "part " << p << ": chunk larger than a datagram";
      EXPECT_LE(bytes.size(), 1200u);
      Datagram decoded;
      ASSERT_TRUE(Decode(bytes, &decoded).ok()) << p;
      EXPECT_EQ(assembler.Apply(std::get<MeshChunk>(decoded.message)), ChunkResult::kApplied);
    }
    ASSERT_TRUE(assembler.complete()) << p;
    EXPECT_TRUE(std::ranges::equal(assembler.positions(), positions)) << p;
    EXPECT_TRUE(std::ranges::equal(assembler.indices(), indices)) << p;
    EXPECT_TRUE(std::ranges::equal(assembler.values(), values)) << p;
  }
}

TEST(ChunkingTest, AMeshChunkMustCarryWhatItsPartSays) {
  // A binding chunk without its weights, or a normals chunk with positions, is malformed.
  const std::vector<uint32_t> indices(4 * 10, 0);
  const std::vector<float> values(4 * 10, 0.25f);
  MeshChunk c;
  FillMeshChunk(w::MeshPart::VisualBinding, {.indices = indices, .values = values}, 0, &c);
  Encoder encoder;
  Datagram decoded;
  ASSERT_TRUE(Decode(encoder.Encode({{}, c}), &decoded).ok());
  MeshChunk no_weights = c;
  no_weights.values.Clear();
  EXPECT_FALSE(Decode(encoder.Encode({{}, no_weights}), &decoded).ok());
  MeshChunk normals;
  FillMeshChunk(w::MeshPart::VisualNormals, {.values = std::span(values).first(30)}, 0, &normals);
  ASSERT_TRUE(Decode(encoder.Encode({{}, normals}), &decoded).ok());
  normals.positions_m.Assign(std::span(values).first(30));
  EXPECT_FALSE(Decode(encoder.Encode({{}, normals}), &decoded).ok());
  // And the assembler refuses a chunk whose arrays do not match its part, decoded or not.
  MeshPartAssembler assembler(100);
  EXPECT_EQ(assembler.Apply(no_weights), ChunkResult::kMismatch);
}

TEST(ChunkingTest, OversizedMeshesAreRefused) {
  MeshPartAssembler assembler(1000);
  MeshChunk c;
  const std::vector<float> positions = FramePositions(5000, 0);
  FillMeshChunk(w::MeshPart::RestPositions, {.positions = positions}, 0, &c);
  EXPECT_EQ(assembler.Apply(c), ChunkResult::kMismatch);
  EXPECT_TRUE(assembler.positions().empty());
}

}  // namespace
}  // namespace hapfem::protocol
