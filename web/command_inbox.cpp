#include "web/command_inbox.hpp"

#include <utility>
#include <vector>

namespace ambd::web {

bool CommandInbox::post(supervisor::OperatorCommand command, InboxClock::duration timeout,
                        Handler on_result, std::uint32_t* id) {
  const std::lock_guard lock(mutex_);
  if (closed_ || posted_.size() + in_flight_.size() >= capacity_) return false;
  command.id = next_id_++;
  if (next_id_ == 0) next_id_ = kFirstId;  // after 2^31 commands: wrap within our half
  if (id != nullptr) *id = command.id;
  posted_.push_back(Entry{command, InboxClock::now() + timeout, std::move(on_result)});
  return true;
}

void CommandInbox::drain_into(daemon::CommandQueue& queue) {
  const std::lock_guard lock(mutex_);
  while (!posted_.empty() && queue.try_push(posted_.front().command)) {
    const std::uint32_t id = posted_.front().command.id;
    in_flight_.emplace(id, std::move(posted_.front()));
    posted_.pop_front();
  }
}

bool CommandInbox::deliver(const supervisor::CommandReply& reply) {
  Answered answered;
  {
    const std::lock_guard lock(mutex_);
    const auto it = in_flight_.find(reply.id);
    if (it == in_flight_.end()) return false;
    answered.emplace_back(std::move(it->second.handler),
                          CommandResult{CommandResult::Outcome::kReplied, reply});
    in_flight_.erase(it);
  }
  call(answered);  // outside the lock: a handler may post again
  return true;
}

void CommandInbox::expire(InboxClock::time_point now) {
  Answered answered;
  {
    const std::lock_guard lock(mutex_);
    const CommandResult timed_out{CommandResult::Outcome::kTimedOut, {}};
    for (auto it = in_flight_.begin(); it != in_flight_.end();) {
      if (it->second.deadline < now) {
        answered.emplace_back(std::move(it->second.handler), timed_out);
        it = in_flight_.erase(it);
      } else {
        ++it;
      }
    }
    for (auto it = posted_.begin(); it != posted_.end();) {
      if (it->deadline < now) {
        answered.emplace_back(std::move(it->handler), timed_out);
        it = posted_.erase(it);
      } else {
        ++it;
      }
    }
  }
  call(answered);
}

void CommandInbox::close() {
  Answered answered;
  {
    const std::lock_guard lock(mutex_);
    closed_ = true;
    const CommandResult closed{CommandResult::Outcome::kClosed, {}};
    for (auto& [id, e] : in_flight_) answered.emplace_back(std::move(e.handler), closed);
    for (auto& e : posted_) answered.emplace_back(std::move(e.handler), closed);
    in_flight_.clear();
    posted_.clear();
  }
  call(answered);
}

std::size_t CommandInbox::pending() const {
  const std::lock_guard lock(mutex_);
  return posted_.size() + in_flight_.size();
}

void CommandInbox::call(Answered& answered) {
  for (auto& [handler, result] : answered) {
    if (handler) handler(result);
  }
}

}  // namespace ambd::web
