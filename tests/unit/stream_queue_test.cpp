// A stream client's send queue: the newest frame of each kind, the oldest-offered first, events
// in order and bounded; memory never grows with the number of frames offered.
#include "web/stream_queue.hpp"

#include <gtest/gtest.h>

namespace {

using ambd::web::StreamFrame;
using ambd::web::StreamKind;
using ambd::web::StreamQueue;

StreamFrame frame(StreamKind k, const std::string& text) {
  return StreamFrame{k, std::make_shared<const std::string>(text)};
}

TEST(StreamQueue, KeepsTheNewestOfEachKindInOfferOrder) {
  StreamQueue q;
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(q.next(), nullptr);
  q.offer(frame(StreamKind::kState, "s1"));
  q.offer(frame(StreamKind::kHarmonics, "h1"));
  q.offer(frame(StreamKind::kState, "s2"));  // replaces s1, now offered after h1
  EXPECT_EQ(q.skipped(), 1u);
  EXPECT_EQ(*q.next(), "h1");
  EXPECT_EQ(*q.next(), "s2");
  EXPECT_EQ(q.next(), nullptr);
  EXPECT_TRUE(q.empty());
}

TEST(StreamQueue, EventsKeepTheirOrderAndAreBounded) {
  StreamQueue q;
  q.offer(frame(StreamKind::kEvent, "e1"));
  q.offer(frame(StreamKind::kTrace, "t1"));
  q.offer(frame(StreamKind::kEvent, "e2"));
  EXPECT_EQ(*q.next(), "e1");
  EXPECT_EQ(*q.next(), "t1");
  EXPECT_EQ(*q.next(), "e2");
  for (std::size_t i = 0; i < StreamQueue::kMaxEvents + 10; ++i) {
    q.offer(frame(StreamKind::kEvent, std::to_string(i)));
  }
  EXPECT_EQ(q.skipped(), 10u);
  EXPECT_EQ(*q.next(), "10");  // the oldest ten went
  std::size_t left = 1;
  while (q.next()) ++left;
  EXPECT_EQ(left, StreamQueue::kMaxEvents);
}

TEST(StreamQueue, AStalledClientHoldsOneFramePerKind) {
  StreamQueue q;
  std::weak_ptr<const std::string> first;
  for (int i = 0; i < 10000; ++i) {
    auto f = frame(StreamKind::kSpectrumDisplacement, std::to_string(i));
    if (i == 0) first = f.text;
    q.offer(std::move(f));
  }
  EXPECT_TRUE(first.expired());  // the skipped frames are freed, not kept
  EXPECT_EQ(*q.next(), "9999");
  EXPECT_EQ(q.next(), nullptr);
}

}  // namespace
