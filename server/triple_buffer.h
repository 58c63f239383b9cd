#pragma once
// A lock-free triple buffer: one writer thread publishes whole values, one reader thread takes
// the newest one; neither ever waits for the other, and the reader never sees a torn value
// (docs/OPERATIONS.md "The loop"). Three slots: the writer's, the reader's, and the one in between
// that changes hands by an atomic exchange. Values are sized at construction (copies of `initial`),
// so publishing allocates nothing as long as the writer only overwrites in place.

#include <array>
#include <atomic>
#include <cstdint>
#include <new>

namespace hapfem::server {

template <typename T>
class TripleBuffer {
 public:
  explicit TripleBuffer(const T& initial = T()) : slots_{{{initial}, {initial}, {initial}}} {}
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  /// Writer thread only: the slot to fill. Realtime-safe.
  T& write_slot() { return slots_[write_].value; }
  /// Writer thread only: makes the filled slot the newest. Realtime-safe.
  void Publish() {
    write_ = static_cast<uint8_t>(middle_.exchange(write_ | kFresh, std::memory_order_acq_rel) &
                                  kIndexMask);
  }

  /// Reader thread only: takes the newest value if one was published since the last call.
  /// @returns true if read_slot() changed. Realtime-safe.
  bool Update() {
    if (!(middle_.load(std::memory_order_relaxed) & kFresh)) return false;
    read_ = static_cast<uint8_t>(middle_.exchange(read_, std::memory_order_acq_rel) & kIndexMask);
    return true;
  }
  /// Reader thread only: the value taken by the last Update (the initial value before one).
  const T& read_slot() const { return slots_[read_].value; }

 private:
  static constexpr uint8_t kIndexMask = 3;
  static constexpr uint8_t kFresh = 4;
  static_assert(std::atomic<uint8_t>::is_always_lock_free);

  struct alignas(64) Slot {
    T value;
  };
  std::array<Slot, 3> slots_;
  alignas(64) uint8_t write_ = 0;               // writer's slot
  alignas(64) std::atomic<uint8_t> middle_{1};  // the slot in between, and whether it is fresh
  alignas(64) uint8_t read_ = 2;                // reader's slot
};

}  // namespace hapfem::server
