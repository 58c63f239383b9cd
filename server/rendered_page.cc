#include "server/rendered_page.h"

#include <algorithm>
#include <thread>

namespace hapfem::server {

std::optional<std::string> RenderedPage::Fresh(int64_t now_ns, int64_t min_interval_ns,
                                               const std::function<void()>& ask,
                                               std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (asked_ns_ < now_ns) {  // no rendering asked for since this request came: ask for one
    const int64_t wait_ns =
        asked_ns_ == INT64_MIN ? 0 : asked_ns_ + min_interval_ns - now_ns;  // the rate's bound
    if (wait_ns > 0) {
      lock.unlock();
      std::this_thread::sleep_for(std::chrono::nanoseconds(wait_ns));
      lock.lock();
    }
    asked_ns_ = std::max(now_ns, asked_ns_ == INT64_MIN ? now_ns : asked_ns_ + min_interval_ns);
    lock.unlock();
    ask();
    lock.lock();
  }
  if (!rendered_.wait_for(lock, timeout, [&] { return rendered_ns_ >= now_ns; }))
    return std::nullopt;
  return page_;
}

void RenderedPage::Store(std::string page, int64_t now_ns) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    page_.swap(page);
    rendered_ns_ = now_ns;
  }
  rendered_.notify_all();
}

}  // namespace hapfem::server
