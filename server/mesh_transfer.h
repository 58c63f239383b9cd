#pragma once
// One session's download of the mesh (docs/PROTOCOL.md section 6): for each part
// (RestPositions, Triangles and the visual surface's), which chunks are still to be sent. A
// MeshRequest queues every chunk of its part unless that part is already on its way (one transfer
// per part and session: repeating the request costs nothing); MissingChunks queues again the ones
// that did not arrive; a new mesh version drops what was queued for the old one. Network thread
// only; Request allocates (once per part and mesh), Take and Missing do not.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "protocol/chunking.h"
#include "protocol/messages.h"

namespace hapfem::server {

class MeshTransfer {
 public:
  struct Chunk {
    wire::MeshPart part;
    int index;
  };

  /// The mesh this transfer is of; 0 before any.
  uint32_t mesh_version() const { return mesh_version_; }
  /// Drops whatever was queued: the scene changed (or a transfer of a new mesh starts).
  void Forget(uint32_t new_mesh_version);
  /// Every chunk of `part` (`chunk_count` of them) of mesh `mesh_version`, unless that part is
  /// on its way already. @returns false if it was (nothing changes).
  bool Request(uint32_t mesh_version, wire::MeshPart part, int chunk_count);
  /// The chunks `indices` of `part` again, if the transfer is of `mesh_version` (indices past
  /// the part are ignored). @returns how many were queued again.
  int Missing(uint32_t mesh_version, wire::MeshPart part, std::span<const uint16_t> indices);
  /// The next chunk to send (parts in their wire order, RestPositions first; chunks in index
  /// order), taken from the queue; nothing if none is left.
  std::optional<Chunk> Take();
  /// Chunks still to send, every part.
  size_t pending() const;

 private:
  static constexpr int kParts = protocol::kMeshPartCount;
  static int PartIndex(wire::MeshPart part) { return static_cast<int>(part); }

  uint32_t mesh_version_ = 0;
  std::array<std::vector<uint8_t>, kParts> pending_;  // one flag per chunk, by part
  std::array<size_t, kParts> pending_count_{};
  std::array<size_t, kParts> cursor_{};  // no pending chunk of the part is below it
};

}  // namespace hapfem::server
