#pragma once
// A page rendered on the network thread and served on the HTTP thread (docs/OPERATIONS.md
// "Metrics and logs"): /metrics reads the sessions' state, which only the network thread may
// read, so the HTTP thread asks for a rendering (posted to the network thread) when its copy is
// older than max_age and waits for it. However many pages are asked for, the network thread
// renders at most one per max_age.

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
  /// HTTP thread: the page if it was rendered within max_age_ns of now_ns; else `ask` is called
  /// (once per rendering: it posts the rendering to the network thread) and the page is waited
  /// for, up to timeout. @returns nothing if no rendering came in time. Blocks: not for the
  /// network or the simulation thread.
  std::optional<std::string> Fresh(int64_t now_ns, int64_t max_age_ns,
                                   const std::function<void()>& ask,
                                   std::chrono::milliseconds timeout);
  /// Network thread: the page as rendered at now_ns. Takes the lock for a swap only.
  void Store(std::string page, int64_t now_ns);

 private:
  std::mutex mutex_;
  std::condition_variable rendered_;
  std::string page_;
  int64_t rendered_ns_ = INT64_MIN;
  bool asked_ = false;  // a rendering is on its way
};

}  // namespace hapfem::server
