#pragma once
// The web server's command inbox: many sessions post operator commands, the main thread
// drains them into the RT loop's CommandQueue (single-producer, single-consumer) and routes
// each reply the loop sends back by its command id to the request that caused it. The RT side
// is unchanged: it still sees one queue and one producer (the main thread); only non-RT
// threads ever take this lock.
//
// A posted command ends in exactly one call of its handler, on the main thread: the loop's
// reply, or a timeout (no reply within the request's time), or closed (the daemon is
// stopping). A reply that comes after its request timed out is still logged by the main
// thread; it has no one to go to.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <utility>
#include <vector>

#include "daemon/rt/event_queue.hpp"
#include "supervisor/operator_command.hpp"

namespace ambd::web {

using InboxClock = std::chrono::steady_clock;

struct CommandResult {
  enum class Outcome : std::uint8_t {
    kReplied,   ///< the loop answered: reply says accepted or refused and why
    kTimedOut,  ///< no reply within the request's timeout (the command may still be taken)
    kClosed,    ///< the daemon is stopping: the command was not sent to the loop
  };
  Outcome outcome = Outcome::kClosed;
  supervisor::CommandReply reply{};  ///< kReplied
};

class CommandInbox {
 public:
  using Handler = std::function<void(const CommandResult&)>;
  /// The inbox's ids: the main thread's own commands (--levitate, scripts, shutdown) count up
  /// from 1 and never reach this, so a reply's id says whose it is.
  static constexpr std::uint32_t kFirstId = 0x8000'0000u;

  /// capacity: commands posted and not yet answered, at most (a flood is refused, not queued).
  explicit CommandInbox(std::size_t capacity = 256) : capacity_(capacity) {}
  CommandInbox(const CommandInbox&) = delete;
  CommandInbox& operator=(const CommandInbox&) = delete;

  /// Any thread: queues command under a new id (returned in *id if given); on_result is
  /// called once, on the main thread. False (and no call) if the inbox is full or closed.
  bool post(supervisor::OperatorCommand command, InboxClock::duration timeout, Handler on_result,
            std::uint32_t* id = nullptr);

  /// Main thread: moves posted commands, oldest first, into queue while it has room.
  void drain_into(daemon::CommandQueue& queue);
  /// Main thread: a reply drained from the loop's event queue. True if it answered a posted
  /// command (its handler was called).
  bool deliver(const supervisor::CommandReply& reply);
  /// Main thread: answers kTimedOut to every command whose deadline is before now.
  void expire(InboxClock::time_point now);
  /// Main thread: answers kClosed to everything not yet answered and refuses new posts.
  void close();

  /// Commands posted and not yet answered.
  [[nodiscard]] std::size_t pending() const;

 private:
  struct Entry {
    supervisor::OperatorCommand command;
    InboxClock::time_point deadline;
    Handler handler;
  };
  using Answered = std::vector<std::pair<Handler, CommandResult>>;
  static void call(Answered& answered);

  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::deque<Entry> posted_;                  // not yet in the loop's queue
  std::map<std::uint32_t, Entry> in_flight_;  // in the loop's queue, waiting for the reply
  std::uint32_t next_id_ = kFirstId;
  bool closed_ = false;
};

}  // namespace ambd::web
