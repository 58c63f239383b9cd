#include "server/rendered_page.h"

namespace hapfem::server {

std::optional<std::string> RenderedPage::Fresh(int64_t now_ns, int64_t max_age_ns,
                                               const std::function<void()>& ask,
                                               std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (rendered_ns_ != INT64_MIN && now_ns - rendered_ns_ <= max_age_ns) return page_;
  if (!asked_) {
    asked_ = true;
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
    asked_ = false;
  }
  rendered_.notify_all();
}

}  // namespace hapfem::server
