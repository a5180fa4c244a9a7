#pragma once
// One stream client's send queue (docs/web-api.md, "Stream"): at most one pending frame of each
// kind, the newest (an older one not yet sent is skipped), and the events in order, at most
// kMaxEvents (past that the oldest is dropped: a client that far behind catches up through
// GET /api/v1/events). So a slow client costs a bounded few shared frames, whatever the rate.
// One thread (the server's).
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "web/stream_frame.hpp"

namespace ambd::web {

class StreamQueue {
 public:
  static constexpr std::size_t kMaxEvents = 256;

  /// Queues frame, replacing a pending one of its kind (counted as skipped).
  void offer(StreamFrame frame);
  /// The frame offered longest ago among those pending (so no kind starves another), or null.
  [[nodiscard]] std::shared_ptr<const std::string> next();
  [[nodiscard]] bool empty() const noexcept;
  /// Frames replaced or dropped before they were sent.
  [[nodiscard]] std::uint64_t skipped() const noexcept { return skipped_; }

 private:
  struct Pending {
    std::shared_ptr<const std::string> text;
    std::uint64_t order = 0;
  };
  std::array<Pending, kStreamKinds> latest_{};
  std::deque<Pending> events_;
  std::uint64_t offered_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace ambd::web
