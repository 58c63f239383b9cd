#pragma once
// A page rendered on the network thread and served on the HTTP thread (docs/OPERATIONS.md
// "Metrics and logs"): /metrics reads the sessions' state, which only the network thread may
// read, so the HTTP thread asks for a rendering (posted to the network thread) and waits for it.
// Every page served was rendered after its request came, so it shows whatever happened before
// the request; however many pages are asked for, the network thread renders at most one per
// min_interval (a request sooner after the last waits for the next).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

namespace hapfem::server {

class RenderedPage {
 public:
  /// HTTP thread: a page rendered at or after now_ns (the request's arrival). `ask` posts a
  /// rendering to the network thread; it is called at most once per min_interval_ns (sooner
  /// after the last, this waits). @returns nothing if no rendering came within timeout.
  /// Blocks: not for the network or the simulation thread.
  std::optional<std::string> Fresh(int64_t now_ns, int64_t min_interval_ns,
                                   const std::function<void()>& ask,
                                   std::chrono::milliseconds timeout);
  /// Network thread: the page as rendered at now_ns. Takes the lock for a swap only.
  void Store(std::string page, int64_t now_ns);

 private:
  std::mutex mutex_;
  std::condition_variable rendered_;
  std::string page_;
  int64_t rendered_ns_ = INT64_MIN;
  int64_t asked_ns_ = INT64_MIN;  // when the newest rendering was asked for
};

}  // namespace hapfem::server
