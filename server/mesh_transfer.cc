#include "server/mesh_transfer.h"

#include <algorithm>

namespace hapfem::server {

void MeshTransfer::Forget(uint32_t new_mesh_version) {
  for (int p = 0; p < kParts; ++p) {
    pending_[p].clear();
    pending_count_[p] = 0;
    cursor_[p] = 0;
  }
  mesh_version_ = new_mesh_version;
}

bool MeshTransfer::Request(uint32_t mesh_version, wire::MeshPart part, int chunk_count) {
  if (mesh_version != mesh_version_) Forget(mesh_version);
  const int p = PartIndex(part);
  if (pending_count_[p] > 0) return false;
  pending_[p].assign(static_cast<size_t>(std::max(0, chunk_count)), 1);
  pending_count_[p] = pending_[p].size();
  cursor_[p] = 0;
  return true;
}

int MeshTransfer::Missing(uint32_t mesh_version, wire::MeshPart part,
                          std::span<const uint16_t> indices) {
  if (mesh_version != mesh_version_) return 0;  // about another mesh
  const int p = PartIndex(part);
  int queued = 0;
  for (const uint16_t index : indices) {
    if (index < pending_[p].size() && !pending_[p][index]) {
      pending_[p][index] = 1;
      ++pending_count_[p];
      cursor_[p] = std::min<size_t>(cursor_[p], index);
      ++queued;
    }
  }
  return queued;
}

size_t MeshTransfer::pending() const {
  size_t n = 0;
  for (size_t count : pending_count_) n += count;
  return n;
}

std::optional<MeshTransfer::Chunk> MeshTransfer::Take() {
  for (int p = 0; p < kParts; ++p) {
    if (pending_count_[p] == 0) continue;
    std::vector<uint8_t>& flags = pending_[p];
    while (!flags[cursor_[p]]) ++cursor_[p];  // a pending chunk is at or past the cursor
    flags[cursor_[p]] = 0;
    --pending_count_[p];
    return Chunk{static_cast<wire::MeshPart>(p), static_cast<int>(cursor_[p]++)};
  }
  return std::nullopt;
}

}  // namespace hapfem::server
