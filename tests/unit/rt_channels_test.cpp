// The RT channels: ParamMailbox (latest value, whole or not at all), SpscRing (FIFO, drops and
// counts when full), across two threads too (run under the tsan preset for the data-race proof).
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "daemon/rt/event_queue.hpp"
#include "daemon/rt/param_mailbox.hpp"
#include "daemon/rt/spsc_ring.hpp"

namespace {

using ambd::daemon::ParamMailbox;
using ambd::daemon::SpscRing;

// A record whose fields must always agree: a torn copy shows as a mismatch.
struct Gains {
  std::uint64_t seq = 0;
  std::array<double, 6> values{};
  std::uint64_t check = 0;
};

Gains make_gains(std::uint64_t seq) {
  Gains g;
  g.seq = seq;
  for (std::size_t i = 0; i < g.values.size(); ++i) g.values[i] = static_cast<double>(seq * 7 + i);
  g.check = ~seq;
  return g;
}

bool consistent(const Gains& g) {
  for (std::size_t i = 0; i < g.values.size(); ++i) {
    if (g.values[i] != static_cast<double>(g.seq * 7 + i)) return false;
  }
  return g.check == ~g.seq;
}

TEST(ParamMailbox, NothingToReadUntilWritten) {
  ParamMailbox<Gains> box(make_gains(0));
  Gains g = make_gains(99);
  EXPECT_FALSE(box.try_read(g));
  EXPECT_EQ(g.seq, 99u);  // untouched
  EXPECT_EQ(box.last_read().seq, 0u);
}

TEST(ParamMailbox, ReaderGetsTheNewestValueOnce) {
  ParamMailbox<Gains> box;
  box.write(make_gains(1));
  box.write(make_gains(2));
  box.write(make_gains(3));
  Gains g;
  ASSERT_TRUE(box.try_read(g));
  EXPECT_EQ(g.seq, 3u);
  EXPECT_TRUE(consistent(g));
  EXPECT_FALSE(box.try_read(g));  // no new value since
  box.write(make_gains(4));
  ASSERT_TRUE(box.try_read(g));
  EXPECT_EQ(g.seq, 4u);
  EXPECT_EQ(box.last_read().seq, 4u);
  EXPECT_EQ(box.writes(), 4u);
}

TEST(ParamMailbox, WriteAndReadDoNotAllocate) {
  ParamMailbox<Gains> box;
  Gains g;
  const ambd::test::AllocationCounter counter;
  for (std::uint64_t k = 0; k < 10000; ++k) {
    box.write(make_gains(k));
    (void)box.try_read(g);
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

// Two threads: the writer publishes 1e6 values as fast as it can; the reader sees only whole
// values, in increasing order, and the last one.
TEST(ParamMailbox, TwoThreadStressNeverTears) {
  constexpr std::uint64_t kWrites = 1'000'000;
  ParamMailbox<Gains> box(make_gains(0));
  std::atomic<bool> done{false};
  const auto start = std::chrono::steady_clock::now();
  std::thread writer([&] {
    for (std::uint64_t k = 1; k <= kWrites; ++k) box.write(make_gains(k));
    done.store(true, std::memory_order_release);
  });
  std::uint64_t last = 0, reads = 0, torn = 0, backwards = 0;
  Gains g;
  auto take = [&] {
    if (!box.try_read(g)) return;
    ++reads;
    if (!consistent(g)) ++torn;
    if (g.seq <= last) ++backwards;
    last = g.seq;
  };
  while (!done.load(std::memory_order_acquire)) take();
  take();  // the writer's last value, if not yet seen
  writer.join();
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(last, kWrites);
  EXPECT_GT(reads, 0u);
  EXPECT_LT(elapsed_s, 10.0);  // generous: tsan and a shared machine
}

TEST(SpscRing, FifoOrderAndEmpty) {
  SpscRing<int, 4> ring;
  int v = -1;
  EXPECT_FALSE(ring.try_pop(v));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(ring.try_push(i));
  EXPECT_EQ(ring.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.try_pop(v));
}

TEST(SpscRing, FullRingDropsAndCountsNewRecords) {
  SpscRing<int, 4> ring;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.try_push(i));
  EXPECT_FALSE(ring.try_push(100));
  EXPECT_FALSE(ring.try_push(101));
  EXPECT_EQ(ring.dropped(), 2u);
  int v = -1;
  ASSERT_TRUE(ring.try_pop(v));
  EXPECT_EQ(v, 0);  // the oldest survive; the dropped were the new ones
  EXPECT_TRUE(ring.try_push(4));
  for (int expect : {1, 2, 3, 4}) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, expect);
  }
  EXPECT_EQ(ring.dropped(), 2u);
}

TEST(SpscRing, WrapsManyTimes) {
  SpscRing<std::uint64_t, 8> ring;
  std::uint64_t v = 0;
  for (std::uint64_t k = 0; k < 1000; ++k) {
    ASSERT_TRUE(ring.try_push(k));
    ASSERT_TRUE(ring.try_pop(v));
    ASSERT_EQ(v, k);
  }
}

// Two threads, 1e6 records through a small ring: what arrives is in order with no duplicates,
// and received + dropped == pushed.
TEST(SpscRing, TwoThreadStressKeepsOrderAndAccountsForEveryRecord) {
  constexpr std::uint64_t kPushes = 1'000'000;
  auto ring = std::make_unique<SpscRing<Gains, 256>>();
  std::atomic<bool> done{false};
  std::uint64_t accepted = 0;
  const auto start = std::chrono::steady_clock::now();
  std::thread producer([&] {
    for (std::uint64_t k = 1; k <= kPushes; ++k) {
      if (ring->try_push(make_gains(k))) ++accepted;
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t received = 0, last = 0, bad = 0;
  Gains g;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    bool any = false;
    while (ring->try_pop(g)) {
      any = true;
      ++received;
      if (!consistent(g) || g.seq <= last) ++bad;
      last = g.seq;
    }
    if (finished && !any) break;
  }
  producer.join();
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(received, accepted);
  EXPECT_EQ(received + ring->dropped(), kPushes);
  EXPECT_LT(elapsed_s, 10.0);
}

TEST(EventQueue, CarriesSupervisorEventsAndReplies) {
  auto queue = std::make_unique<ambd::daemon::EventQueue>();
  ambd::daemon::LoopEvent e;
  e.kind = ambd::daemon::LoopEvent::Kind::kReply;
  e.reply.id = 42;
  e.reply.accepted = true;
  ASSERT_TRUE(queue->try_push(e));
  ambd::daemon::LoopEvent out;
  ASSERT_TRUE(queue->try_pop(out));
  EXPECT_EQ(out.kind, ambd::daemon::LoopEvent::Kind::kReply);
  EXPECT_EQ(out.reply.id, 42u);
  EXPECT_TRUE(out.reply.accepted);
}

}  // namespace
