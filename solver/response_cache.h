#pragma once
// A fixed number of slots, each holding the three columns of a constant system's inverse for
// one node (its response to a unit force, GroupSystem::UnitResponse), computed when a contact
// first needs them and kept until the least recently used slot is taken for another node.
// The contact compliance W = H A^-1 H^T is built from them (docs/HAPTICS.md). Storage is
// allocated once; lookups and insertions allocate nothing.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace hapfem {

class ResponseCache {
 public:
  /// @param nodes of the system (rows = 3 * nodes), @param capacity slots, >= 1.
  ResponseCache(int nodes, int capacity);

  /// The slot holding node `local`'s columns, or -1; marks it used at `stamp`.
  int Find(int local, int64_t stamp);
  /// Takes a slot for `local` (a free one, else the least recently used one not used at
  /// `stamp`), or -1 when every slot was used at `stamp`. The caller fills Columns(slot).
  int Insert(int local, int64_t stamp);
  /// (3 * nodes) x 3.
  auto Columns(int slot) { return columns_.middleCols<3>(3 * slot); }
  auto Columns(int slot) const { return columns_.middleCols<3>(3 * slot); }
  /// Forgets every node.
  void Clear();

  int capacity() const { return static_cast<int>(owner_.size()); }

 private:
  Eigen::MatrixXf columns_;
  std::vector<int> slot_of_;       // per node, -1 when not cached
  std::vector<int> owner_;         // per slot, -1 when free
  std::vector<int64_t> last_use_;  // per slot
};

}  // namespace hapfem
