#include "web/stream_queue.hpp"

namespace ambd::web {

void StreamQueue::offer(StreamFrame frame) {
  if (!frame.text) return;
  Pending p{std::move(frame.text), ++offered_};
  if (frame.kind == StreamKind::kEvent) {
    if (events_.size() >= kMaxEvents) {
      events_.pop_front();
      ++skipped_;
    }
    events_.push_back(std::move(p));
    return;
  }
  Pending& slot = latest_[static_cast<std::size_t>(frame.kind)];
  if (slot.text) ++skipped_;
  slot = std::move(p);
}

std::shared_ptr<const std::string> StreamQueue::next() {
  Pending* oldest = events_.empty() ? nullptr : &events_.front();
  for (Pending& p : latest_) {
    if (p.text && (oldest == nullptr || p.order < oldest->order)) oldest = &p;
  }
  if (oldest == nullptr) return nullptr;
  auto text = std::move(oldest->text);
  if (!events_.empty() && oldest == &events_.front()) {
    events_.pop_front();
  } else {
    oldest->text.reset();
  }
  return text;
}

bool StreamQueue::empty() const noexcept {
  if (!events_.empty()) return false;
  for (const Pending& p : latest_) {
    if (p.text) return false;
  }
  return true;
}

}  // namespace ambd::web
