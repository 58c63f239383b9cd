#pragma once
// The C API's per-session queue of events (hapfem_next_event): a fixed ring, allocated once,
// written by whichever thread holds the client's lock (the network thread as it handles a
// datagram or timer; a caller sending a pose or closing) and read by one caller thread without
// a lock. Writers are serialised by that lock, so the ring is single-producer,
// single-consumer; a full ring drops the new event and counts it.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "hapfem/hapfem_client.h"

namespace hapfem::c_api {

class EventQueue {
 public:
  static constexpr size_t kCapacity = 1024;  // hapfem_client.h says so
  static_assert(std::atomic<size_t>::is_always_lock_free);

  EventQueue() : events_(std::make_unique<hapfem_event[]>(kCapacity)) {}

  /// Writer (under the client's lock). Never waits, never allocates. @returns false if full.
  bool Push(const hapfem_event& event) {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) == kCapacity) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    events_[tail % kCapacity] = event;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  /// Reader (one thread at a time). Never waits. @returns false if empty.
  bool Pop(hapfem_event* event) {
    const size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return false;
    *event = events_[head % kCapacity];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  /// Any thread: events dropped because the queue was full.
  uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::unique_ptr<hapfem_event[]> events_;
  std::atomic<size_t> head_{0}, tail_{0};  // counts of events read and written
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace hapfem::c_api
