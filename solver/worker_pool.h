#pragma once
// Persistent worker threads for the groups of a step. The calling thread takes part, so a pool
// of N threads starts N - 1 workers; N = 1 runs everything on the caller. Task i runs on
// thread i mod N. Run() takes no lock and allocates nothing: between batches a worker spins
// briefly (the batches of one step follow each other within microseconds), then sleeps on an
// atomic (futex); the caller waits for every worker to report its batch done.

#include <atomic>
#include <thread>
#include <vector>

namespace hapfem {

class WorkerPool {
 public:
  using Task = void (*)(void* context, int task);

  /// @param threads >= 1, the caller included.
  /// @param pin pins worker w to the w-th CPU this process may use (wrapping around), leaving
  ///        the first to the caller; where the system refuses, the workers stay unpinned.
  explicit WorkerPool(int threads, bool pin = false);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  /// True when every worker was pinned (false for a pool without workers).
  bool pinned() const { return pinned_; }

  /// Runs task(context, i) for i in [0, count) and returns when all are done. Call from one
  /// thread at a time. Realtime-safe.
  void Run(int count, Task task, void* context);

 private:
  void WorkerLoop(int worker);
  void RunShare(int thread) const;

  std::vector<std::thread> workers_;
  bool pinned_ = false;
  // Batch description, written by Run before generation_ is bumped (release) and read by the
  // workers after they see the bump (acquire).
  int count_ = 0;
  Task task_ = nullptr;
  void* context_ = nullptr;
  std::atomic<int> generation_{0};  // int: std::atomic<int>::wait is a futex on Linux
  std::atomic<int> workers_done_{0};
  std::atomic<bool> stop_{false};
  static_assert(std::atomic<int>::is_always_lock_free);
};

}  // namespace hapfem
