#include "protocol/chunking.h"

#include <algorithm>
#include <cmath>

namespace hapfem::protocol {
namespace {

// Serial-number order of frame ids (they wrap at 2^32): a is newer than b.
bool Newer(uint32_t a, uint32_t b) { return static_cast<int32_t>(a - b) > 0; }

struct Range {
  uint32_t first, count;
};

Range ChunkRange(int total, int per_chunk, int index) {
  const int first = index * per_chunk;
  return {static_cast<uint32_t>(first), static_cast<uint32_t>(std::min(per_chunk, total - first))};
}

}  // namespace

int VerticesPerChunk(wire::VertexEncoding encoding) {
  return encoding == wire::VertexEncoding::Quantized16 ? kQuantizedVerticesPerChunk
                                                       : kFloatVerticesPerChunk;
}

int ChunkCount(int count, int per_chunk) { return (count + per_chunk - 1) / per_chunk; }

uint16_t Quantize(float x, float lo, float hi) {
  if (!(hi > lo)) return 0;
  const float t = std::clamp((x - lo) / (hi - lo), 0.0f, 1.0f);
  return static_cast<uint16_t>(std::lround(t * 65535.0f));
}

float Dequantize(uint16_t q, float lo, float hi) { return lo + (hi - lo) * (q / 65535.0f); }

void FillVertexFrameChunk(std::span<const float> positions, wire::VertexEncoding encoding,
                          const wire::Bounds& bounds, int index, VertexFrameChunk* out) {
  const int vertices = static_cast<int>(positions.size() / 3);
  const int per = VerticesPerChunk(encoding);
  const Range r = ChunkRange(vertices, per, index);
  out->first_vertex = r.first;
  out->count = static_cast<uint16_t>(r.count);
  out->chunk_index = static_cast<uint16_t>(index);
  out->chunk_count = static_cast<uint16_t>(ChunkCount(vertices, per));
  out->encoding = encoding;
  out->bounds = bounds;
  const std::span<const float> values = positions.subspan(3 * r.first, 3 * r.count);
  out->positions_m.Clear();
  out->quantized.Clear();
  if (encoding == wire::VertexEncoding::Float32) {
    out->positions_m.Assign(values);
    return;
  }
  const float lo[3] = {bounds.min_m().x(), bounds.min_m().y(), bounds.min_m().z()};
  const float hi[3] = {bounds.max_m().x(), bounds.max_m().y(), bounds.max_m().z()};
  for (size_t k = 0; k < values.size(); ++k)
    out->quantized.PushBack(Quantize(values[k], lo[k % 3], hi[k % 3]));
}

namespace {

// The self-describing header of chunk `index` of a mesh part of `total` elements.
Range FillMeshChunkHeader(wire::MeshPart part, int total, int per_chunk, int index,
                          MeshChunk* out) {
  const Range r = ChunkRange(total, per_chunk, index);
  out->part = part;
  out->total_count = static_cast<uint32_t>(total);
  out->first_index = r.first;
  out->count = static_cast<uint16_t>(r.count);
  out->chunk_index = static_cast<uint16_t>(index);
  out->chunk_count = static_cast<uint16_t>(ChunkCount(total, per_chunk));
  out->positions_m.Clear();
  out->indices.Clear();
  out->values.Clear();
  return r;
}

}  // namespace

MeshPartShape ShapeOf(wire::MeshPart part) {
  switch (part) {
    case wire::MeshPart::RestPositions:
      return {3, 0, 0, 80};
    case wire::MeshPart::Triangles:
      return {0, 3, 0, 80};
    case wire::MeshPart::VisualTriangles:
      return {0, 3, 0, 80};
    case wire::MeshPart::VisualBinding:
      return {0, 4, 4, 30};
    case wire::MeshPart::VisualNormals:
      return {0, 0, 3, 80};
    case wire::MeshPart::VisualTexCoords:
      return {0, 0, 2, 120};
  }
  return {};
}

int ElementCount(wire::MeshPart part, const MeshPartData& data) {
  const MeshPartShape shape = ShapeOf(part);
  if (shape.positions > 0) return static_cast<int>(data.positions.size() / shape.positions);
  if (shape.indices > 0) return static_cast<int>(data.indices.size() / shape.indices);
  return static_cast<int>(data.values.size() / shape.values);
}

void FillMeshChunk(wire::MeshPart part, const MeshPartData& data, int index, MeshChunk* out) {
  const MeshPartShape shape = ShapeOf(part);
  const Range r = FillMeshChunkHeader(part, ElementCount(part, data), shape.per_chunk, index, out);
  out->positions_m.Assign(
      data.positions.subspan(shape.positions * r.first, shape.positions * r.count));
  out->indices.Assign(data.indices.subspan(shape.indices * r.first, shape.indices * r.count));
  out->values.Assign(data.values.subspan(shape.values * r.first, shape.values * r.count));
}

VertexFrameAssembler::VertexFrameAssembler(uint32_t vertex_count)
    : vertex_count_(vertex_count),
      positions_(3 * size_t{vertex_count}, 0.0f),
      frame_of_vertex_(vertex_count, 0),
      written_(vertex_count, 0) {}

ChunkResult VertexFrameAssembler::Apply(const VertexFrameChunk& c) {
  if (uint64_t{c.first_vertex} + c.count > vertex_count_) return ChunkResult::kMismatch;
  if (!any_ || Newer(c.frame_id, newest_)) {
    if (any_ && newest_received_ < vertex_count_) ++incomplete_replaced_;
    any_ = true;
    newest_ = c.frame_id;
    newest_received_ = 0;
  }
  const bool quantized = c.encoding == wire::VertexEncoding::Quantized16;
  const float lo[3] = {c.bounds.min_m().x(), c.bounds.min_m().y(), c.bounds.min_m().z()};
  const float hi[3] = {c.bounds.max_m().x(), c.bounds.max_m().y(), c.bounds.max_m().z()};
  int applied = 0, duplicate = 0;
  for (uint32_t k = 0; k < c.count; ++k) {
    const uint32_t v = c.first_vertex + k;
    if (written_[v] && !Newer(c.frame_id, frame_of_vertex_[v])) {
      duplicate += frame_of_vertex_[v] == c.frame_id;
      continue;
    }
    for (int d = 0; d < 3; ++d) {
      positions_[3 * v + d] =
          quantized ? Dequantize(c.quantized[3 * k + d], lo[d], hi[d]) : c.positions_m[3 * k + d];
    }
    written_[v] = 1;
    frame_of_vertex_[v] = c.frame_id;
    ++applied;
    if (c.frame_id == newest_) ++newest_received_;
  }
  if (applied > 0) return ChunkResult::kApplied;
  return duplicate > 0 ? ChunkResult::kDuplicate : ChunkResult::kStale;
}

MeshPartAssembler::MeshPartAssembler(uint32_t max_elements) : max_elements_(max_elements) {}

ChunkResult MeshPartAssembler::Apply(const MeshChunk& c) {
  if (c.total_count > max_elements_) return ChunkResult::kMismatch;
  if (started_ && c.mesh_version != mesh_version_ && !Newer(c.mesh_version, mesh_version_))
    return ChunkResult::kStale;
  if (!started_ || c.mesh_version != mesh_version_) {
    started_ = true;
    part_ = c.part;
    mesh_version_ = c.mesh_version;
    total_count_ = c.total_count;
    chunk_count_ = c.chunk_count;
    received_count_ = 0;
    received_.assign(chunk_count_, 0);
    const MeshPartShape shape = ShapeOf(part_);
    positions_.assign(shape.positions * size_t{total_count_}, 0.0f);
    indices_.assign(shape.indices * size_t{total_count_}, 0);
    values_.assign(shape.values * size_t{total_count_}, 0.0f);
  }
  const MeshPartShape shape = ShapeOf(part_);
  const Range r = ChunkRange(static_cast<int>(total_count_), shape.per_chunk, c.chunk_index);
  if (c.part != part_ || c.total_count != total_count_ || c.chunk_count != chunk_count_ ||
      c.chunk_index >= chunk_count_ || c.first_index != r.first || c.count != r.count ||
      c.positions_m.size() != shape.positions * r.count ||
      c.indices.size() != shape.indices * r.count || c.values.size() != shape.values * r.count)
    return ChunkResult::kMismatch;
  if (received_[c.chunk_index]) return ChunkResult::kDuplicate;
  std::copy(c.positions_m.begin(), c.positions_m.end(),
            positions_.begin() + shape.positions * r.first);
  std::copy(c.indices.begin(), c.indices.end(), indices_.begin() + shape.indices * r.first);
  std::copy(c.values.begin(), c.values.end(), values_.begin() + shape.values * r.first);
  received_[c.chunk_index] = 1;
  ++received_count_;
  return ChunkResult::kApplied;
}

void MeshPartAssembler::Missing(BoundedVector<uint16_t, kMaxMissingChunks>* out) const {
  out->Clear();
  for (uint16_t i = 0; i < chunk_count_; ++i)
    if (!received_[i] && !out->PushBack(i)) return;
}

}  // namespace hapfem::protocol
