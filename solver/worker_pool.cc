#include "solver/worker_pool.h"

namespace hapfem {

WorkerPool::WorkerPool(int threads) {
  for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { WorkerLoop(w); });
}

WorkerPool::~WorkerPool() {
  stop_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void WorkerPool::RunShare(int thread) const {
  for (int i = thread; i < count_; i += threads()) task_(context_, i);
}

void WorkerPool::WorkerLoop(int worker) {
  int seen = 0;
  while (true) {
    generation_.wait(seen, std::memory_order_acquire);
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    RunShare(worker);
    workers_done_.fetch_add(1, std::memory_order_release);
  }
}

void WorkerPool::Run(int count, Task task, void* context) {
  count_ = count;
  task_ = task;
  context_ = context;
  if (!workers_.empty()) {
    workers_done_.store(0, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
  }
  RunShare(0);
  while (workers_done_.load(std::memory_order_acquire) < static_cast<int>(workers_.size())) {
    std::this_thread::yield();
  }
}

}  // namespace hapfem
