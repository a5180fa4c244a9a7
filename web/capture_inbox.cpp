#include "web/capture_inbox.hpp"

#include <utility>

namespace ambd::web {

bool CaptureInbox::post(double seconds_s, Handler on_window) {
  const std::lock_guard lock(mutex_);
  if (closed_ || waiting_.size() >= capacity_) return false;
  waiting_.push_back(Request{seconds_s, std::move(on_window)});
  return true;
}

std::deque<CaptureInbox::Request> CaptureInbox::take_all() {
  const std::lock_guard lock(mutex_);
  return std::exchange(waiting_, {});
}

void CaptureInbox::serve(const Window& window) {
  for (Request& r : take_all()) r.handler(window(r.seconds_s));  // outside the lock
}

void CaptureInbox::close() {
  {
    const std::lock_guard lock(mutex_);
    closed_ = true;
  }
  for (Request& r : take_all()) r.handler(std::nullopt);
}

}  // namespace ambd::web
