// The web server's channels: the command inbox (many posters, one drain into the loop's
// SPSC queue, each reply back to its request by id) and the status board (one writer, many
// readers, whole copies).
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "web/command_inbox.hpp"
#include "web/status_board.hpp"

namespace {

using ambd::daemon::CommandQueue;
using ambd::supervisor::CommandReply;
using ambd::supervisor::CommandType;
using ambd::supervisor::OperatorCommand;
using ambd::supervisor::Reason;
using ambd::web::CommandInbox;
using ambd::web::CommandResult;
using ambd::web::InboxClock;
using namespace std::chrono_literals;

// The RT loop's side, as far as the inbox sees it: take each command, answer it by id.
std::vector<CommandReply> answer_all(CommandQueue& queue, bool accept) {
  std::vector<CommandReply> replies;
  OperatorCommand c;
  while (queue.try_pop(c)) {
    replies.push_back(
        CommandReply{c.id, c.type, accept, accept ? Reason::kNone : Reason::kWrongState});
  }
  return replies;
}

TEST(WebCommandInbox, EachReplyGoesToTheRequestThatCausedIt) {
  CommandInbox inbox;
  CommandQueue queue;
  std::vector<CommandResult> got(3);
  std::vector<std::uint32_t> ids(3);
  ASSERT_TRUE(inbox.post(
      OperatorCommand::levitate(), 1s, [&](const CommandResult& r) { got[0] = r; }, &ids[0]));
  ASSERT_TRUE(inbox.post(
      OperatorCommand::set_speed(12.5), 1s, [&](const CommandResult& r) { got[1] = r; }, &ids[1]));
  ASSERT_TRUE(inbox.post(
      OperatorCommand::land(), 1s, [&](const CommandResult& r) { got[2] = r; }, &ids[2]));
  EXPECT_GE(ids[0], CommandInbox::kFirstId);
  EXPECT_NE(ids[0], ids[1]);
  inbox.drain_into(queue);
  EXPECT_EQ(queue.size(), 3u);
  auto replies = answer_all(queue, true);
  // Answered out of order, and one reply that is not ours (the main thread's own id 1).
  EXPECT_FALSE(inbox.deliver(CommandReply{1, CommandType::kLand, true, Reason::kNone}));
  EXPECT_TRUE(inbox.deliver(replies[2]));
  EXPECT_TRUE(inbox.deliver(replies[0]));
  EXPECT_TRUE(inbox.deliver(replies[1]));
  EXPECT_FALSE(inbox.deliver(replies[1]));  // answered once only
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(got[i].outcome, CommandResult::Outcome::kReplied);
    EXPECT_EQ(got[i].reply.id, ids[i]);
  }
  EXPECT_EQ(got[1].reply.type, CommandType::kSetSpeed);
  EXPECT_EQ(inbox.pending(), 0u);
}

TEST(WebCommandInbox, AFullLoopQueueKeepsTheRestForTheNextDrain) {
  CommandInbox inbox(1000);
  CommandQueue queue;
  int replied = 0;
  const std::size_t n = CommandQueue::capacity() + 10;
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_TRUE(inbox.post(OperatorCommand::reset(), 1s, [&](const CommandResult&) { ++replied; }));
  }
  inbox.drain_into(queue);
  EXPECT_EQ(queue.size(), CommandQueue::capacity());
  for (const auto& r : answer_all(queue, false)) EXPECT_TRUE(inbox.deliver(r));
  inbox.drain_into(queue);
  EXPECT_EQ(queue.size(), 10u);
  for (const auto& r : answer_all(queue, false)) EXPECT_TRUE(inbox.deliver(r));
  EXPECT_EQ(replied, static_cast<int>(n));
}

TEST(WebCommandInbox, TimesOutClosesAndRefusesWhenFull) {
  CommandInbox inbox(2);
  CommandQueue queue;
  std::vector<CommandResult::Outcome> outcomes;
  auto record = [&](const CommandResult& r) { outcomes.push_back(r.outcome); };
  ASSERT_TRUE(inbox.post(OperatorCommand::levitate(), 10ms, record));
  inbox.drain_into(queue);
  ASSERT_TRUE(inbox.post(OperatorCommand::land(), 10s, record));
  EXPECT_FALSE(inbox.post(OperatorCommand::reset(), 10s, record));  // capacity 2
  inbox.expire(InboxClock::now() + 1s);
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_EQ(outcomes[0], CommandResult::Outcome::kTimedOut);
  // The late reply to the timed-out command has no one to go to.
  const auto late = answer_all(queue, true);
  ASSERT_EQ(late.size(), 1u);
  EXPECT_FALSE(inbox.deliver(late[0]));
  inbox.close();
  ASSERT_EQ(outcomes.size(), 2u);
  EXPECT_EQ(outcomes[1], CommandResult::Outcome::kClosed);
  EXPECT_FALSE(inbox.post(OperatorCommand::reset(), 1s, record));
}

TEST(WebCommandInbox, ManyPostersOneDrain) {
  CommandInbox inbox(100000);
  CommandQueue queue;
  std::atomic<int> replied{0};
  std::atomic<bool> posting{true};
  constexpr int kThreads = 4, kEach = 500;
  std::vector<std::thread> posters;
  for (int t = 0; t < kThreads; ++t) {
    posters.emplace_back([&] {
      for (int i = 0; i < kEach; ++i) {
        while (!inbox.post(OperatorCommand::reset(), 10s, [&](const CommandResult& r) {
          if (r.outcome == CommandResult::Outcome::kReplied) ++replied;
        })) {
          std::this_thread::yield();
        }
      }
    });
  }
  std::thread done([&] {
    for (auto& p : posters) p.join();
    posting = false;
  });
  while (posting || inbox.pending() > 0) {
    inbox.drain_into(queue);
    for (const auto& r : answer_all(queue, true)) EXPECT_TRUE(inbox.deliver(r));
  }
  done.join();
  EXPECT_EQ(replied.load(), kThreads * kEach);
}

TEST(WebStatusBoard, ReadersSeeWholeSnapshots) {
  ambd::web::StatusBoard board(10000.0);
  EXPECT_EQ(board.read().sequence, 0u);
  std::atomic<bool> stop{false};
  std::atomic<int> torn{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t) {
    readers.emplace_back([&] {
      while (!stop) {
        const auto s = board.read();
        // The writer keeps these three equal: a torn copy would mix two publications.
        if (s.loop.periods != s.counters.starts || s.loop.overruns != s.loop.periods) ++torn;
      }
    });
  }
  for (std::uint64_t i = 1; i <= 20000; ++i) {
    ambd::daemon::LoopStatus loop{};
    loop.periods = i;
    loop.overruns = i;
    ambd::daemon::Counters counters{};
    counters.starts = i;
    board.publish(loop, counters);
  }
  stop = true;
  for (auto& r : readers) r.join();
  EXPECT_EQ(torn.load(), 0);
  const auto last = board.read();
  EXPECT_EQ(last.sequence, 20000u);
  EXPECT_EQ(last.loop.periods, 20000u);
  EXPECT_EQ(last.rate_hz, 10000.0);
}

}  // namespace
