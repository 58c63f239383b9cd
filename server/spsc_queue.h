#pragma once
// A bounded single-producer single-consumer queue of values, lock-free (Lamport's ring with
// acquire/release indices). A full queue refuses the value: the producer counts it, never waits.
// Move-only values (a std::unique_ptr handed from one thread to the other) move in and out; a
// refused one stays with the producer.

#include <array>
#include <atomic>
#include <cstddef>
#include <optional>
#include <utility>

namespace hapfem::server {

template <typename T, size_t N>
class SpscQueue {
 public:
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::atomic<size_t>::is_always_lock_free);

  /// Producer thread only. @returns false (value dropped) if full. Realtime-safe.
  bool TryPush(const T& value) {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) == N) return false;
    items_[tail & (N - 1)] = value;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  /// Producer thread only: moves `value` in, or leaves it as it was (false) if full.
  /// Realtime-safe if T's move is.
  bool TryPush(T&& value) {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) == N) return false;
    items_[tail & (N - 1)] = std::move(value);
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Consumer thread only. Realtime-safe.
  std::optional<T> TryPop() {
    const size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return std::nullopt;
    T value = std::move(items_[head & (N - 1)]);
    head_.store(head + 1, std::memory_order_release);
    return value;
  }

 private:
  std::array<T, N> items_{};
  alignas(64) std::atomic<size_t> head_{0};
  alignas(64) std::atomic<size_t> tail_{0};
};

}  // namespace hapfem::server
