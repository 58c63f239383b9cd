#pragma once
// Splitting the mesh and the vertex frames into self-describing chunks that each fit one
// datagram, and putting them back together with bounded memory (docs/PROTOCOL.md "Chunking").
//
// Vertex frames: chunk i of a frame of n vertices holds vertices [i * per, min(n, (i+1) * per))
// where per depends on the encoding; each chunk is applicable on its own, so a lost chunk
// leaves one range a frame behind. The assembler keeps, per vertex, the frame it last wrote:
// an older chunk never overwrites a newer one (reordering), a repeated one is a duplicate, and
// a newer frame simply replaces an incomplete older one range by range.
//
// Mesh parts (rest positions, triangles, the visual surface): every chunk is needed; the assembler
// reports the missing chunk indices for a MissingChunks request (selective repeat).

#include <cstdint>
#include <span>
#include <vector>

#include "protocol/messages.h"

namespace hapfem::protocol {

// Elements per chunk: inside 1200 bytes with the envelope and the chunk's own fields
// (SchemaTest measures 82 float and 164 quantized vertices as the most that fit).
inline constexpr int kFloatVerticesPerChunk = 80;
inline constexpr int kQuantizedVerticesPerChunk = 160;
static_assert(3 * kFloatVerticesPerChunk <= kMaxChunkFloats);
static_assert(3 * kQuantizedVerticesPerChunk <= kMaxChunkQuantized);

/// What one element of a mesh part is in its chunks (docs/PROTOCOL.md section 6): so many
/// floats in positions_m, indices and floats in values, and how many elements a chunk holds
/// (at most 960 bytes of them).
struct MeshPartShape {
  uint32_t positions = 0, indices = 0, values = 0;
  int per_chunk = 0;
};
inline constexpr int kMeshPartCount = static_cast<int>(wire::MeshPart::MAX) + 1;
MeshPartShape ShapeOf(wire::MeshPart part);

int VerticesPerChunk(wire::VertexEncoding encoding);
/// Chunks of a part or frame of `count` elements, `per_chunk` each.
int ChunkCount(int count, int per_chunk);

/// Quantizes one coordinate into the box [lo, hi] (16 bits) and back.
uint16_t Quantize(float x, float lo, float hi);
float Dequantize(uint16_t q, float lo, float hi);

/// Chunk `index` of a vertex frame: positions holds 3 floats per vertex, m; bounds spans them
/// (used by the quantized encoding). `out`'s ids (object, mesh version, frame, tick) are set by
/// the caller; this sets the range, the counts and the data.
void FillVertexFrameChunk(std::span<const float> positions, wire::VertexEncoding encoding,
                          const wire::Bounds& bounds, int index, VertexFrameChunk* out);

/// A whole mesh part: ShapeOf(part) of each per element (the others empty).
struct MeshPartData {
  std::span<const float> positions = {};
  std::span<const uint32_t> indices = {};
  std::span<const float> values = {};
};
/// Elements of a part (from whichever array its shape uses).
int ElementCount(wire::MeshPart part, const MeshPartData& data);
/// Chunk `index` of a mesh part. `out`'s ids (object, mesh version) are set by the caller.
void FillMeshChunk(wire::MeshPart part, const MeshPartData& data, int index, MeshChunk* out);

enum class ChunkResult : uint8_t {
  kApplied,
  kDuplicate,  // already held (same frame, or a mesh chunk received before)
  kStale,      // older than what the range holds
  kMismatch,   // does not fit this object: other vertex count, range or totals
};

class VertexFrameAssembler {
 public:
  /// Memory: 3 floats and one frame id per vertex, fixed here.
  explicit VertexFrameAssembler(uint32_t vertex_count);

  ChunkResult Apply(const VertexFrameChunk& chunk);

  /// Newest position of every vertex, 3 floats each, m (zeros before any chunk).
  std::span<const float> positions() const { return positions_; }
  bool any() const { return any_; }
  uint32_t newest_frame() const { return newest_; }
  /// Every vertex holds the newest frame.
  bool newest_complete() const { return any_ && newest_received_ == vertex_count_; }
  /// Frames replaced by a newer one before they were complete.
  uint64_t incomplete_frames_replaced() const { return incomplete_replaced_; }

 private:
  uint32_t vertex_count_;
  std::vector<float> positions_;
  std::vector<uint32_t> frame_of_vertex_;
  std::vector<uint8_t> written_;  // the vertex holds some frame
  bool any_ = false;
  uint32_t newest_ = 0;
  uint32_t newest_received_ = 0;  // vertices holding the newest frame
  uint64_t incomplete_replaced_ = 0;
};

class MeshPartAssembler {
 public:
  /// Parts larger than max_elements are refused (kMismatch): memory stays bounded.
  explicit MeshPartAssembler(uint32_t max_elements);

  /// A chunk of a newer mesh version restarts the assembly.
  ChunkResult Apply(const MeshChunk& chunk);

  bool started() const { return started_; }
  bool complete() const { return started_ && received_count_ == chunk_count_; }
  uint32_t mesh_version() const { return mesh_version_; }
  /// Indices of chunks not received yet, ascending, as many as fit.
  void Missing(BoundedVector<uint16_t, kMaxMissingChunks>* out) const;
  /// The part, as ShapeOf(its part) says.
  std::span<const float> positions() const { return positions_; }
  std::span<const uint32_t> indices() const { return indices_; }
  std::span<const float> values() const { return values_; }

 private:
  uint32_t max_elements_;
  bool started_ = false;
  wire::MeshPart part_ = wire::MeshPart::RestPositions;
  uint32_t mesh_version_ = 0, total_count_ = 0;
  uint16_t chunk_count_ = 0;
  uint32_t received_count_ = 0;
  std::vector<uint8_t> received_;
  std::vector<float> positions_;
  std::vector<uint32_t> indices_;
  std::vector<float> values_;
};

}  // namespace hapfem::protocol
