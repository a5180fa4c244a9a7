#pragma once
// GET /api/v1/capture?seconds=S reads the trip-capture ring, which the main thread owns (the
// Records keep it and feed it from the loop's telemetry ring; no other thread may touch it).
// So a web session posts its request here and the main thread, once per drain (every 20 ms),
// copies each window out of the ring and hands it to the request's handler; formatting the
// CSV is the handler's business, off the main thread. Like the command inbox: only non-RT
// threads ever take this lock, and a flood is refused, not queued.
#include <cstddef>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

#include "daemon/rt/rt_loop.hpp"

namespace ambd::web {

class CaptureInbox {
 public:
  /// The records of the window, oldest first; nothing: the daemon is stopping.
  using Handler = std::function<void(std::optional<std::vector<daemon::TelemetryRecord>>)>;
  /// The ring's newest seconds_s of records, oldest first (the main thread's reader).
  using Window = std::function<std::vector<daemon::TelemetryRecord>(double seconds_s)>;

  /// capacity: requests waiting at most (each answer copies up to the ring's whole span).
  explicit CaptureInbox(std::size_t capacity = 4) : capacity_(capacity) {}
  CaptureInbox(const CaptureInbox&) = delete;
  CaptureInbox& operator=(const CaptureInbox&) = delete;

  /// Any thread: asks for the newest seconds_s; on_window is called once, on the main thread.
  /// False (and no call) if full or closed.
  bool post(double seconds_s, Handler on_window);
  /// Main thread: answers every waiting request with window(its seconds).
  void serve(const Window& window);
  /// Main thread: answers nothing to everything waiting and refuses new posts.
  void close();

 private:
  struct Request {
    double seconds_s = 0.0;
    Handler handler;
  };
  std::deque<Request> take_all();

  std::size_t capacity_;
  std::mutex mutex_;
  std::deque<Request> waiting_;
  bool closed_ = false;
};

/// Where the captures are, for the API (captures_api.hpp).
struct CaptureSource {
  std::filesystem::path dir;     ///< the folder the trip captures are written to (log_dir)
  CaptureInbox* ring = nullptr;  ///< requests for the ring's newest seconds; null: no ring
  double max_seconds_s = 0.0;    ///< the longest S the ring always holds
};

}  // namespace ambd::web
