#include "solver/worker_pool.h"

#include <pthread.h>
#include <sched.h>

#include <chrono>

namespace hapfem {
namespace {

// How long an idle worker polls for the next batch before it sleeps: longer than the gaps
// within a step (the serial bind between two parallel batches), far shorter than a tick.
constexpr std::chrono::microseconds kSpinBeforeSleep{200};

// The index-th CPU of the process's affinity set, wrapping around; -1 if there is none.
int AllowedCpu(int index) {
  cpu_set_t allowed;
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) return -1;
  const int count = CPU_COUNT(&allowed);
  if (count == 0) return -1;
  int seen = 0;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &allowed) && seen++ == index % count) return cpu;
  }
  return -1;
}

bool Pin(pthread_t thread, int index) {
  const int cpu = AllowedCpu(index);
  if (cpu < 0) return false;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(thread, sizeof set, &set) == 0;
}

}  // namespace

WorkerPool::WorkerPool(int threads, bool pin) {
  for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { WorkerLoop(w); });
  pinned_ = pin && !workers_.empty();
  for (int w = 1; w < threads && pin; ++w)
    pinned_ = Pin(workers_[w - 1].native_handle(), w) && pinned_;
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
  using Clock = std::chrono::steady_clock;
  int seen = 0;
  while (true) {
    const auto spin_until = Clock::now() + kSpinBeforeSleep;
    while (generation_.load(std::memory_order_acquire) == seen && Clock::now() < spin_until) {
    }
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
