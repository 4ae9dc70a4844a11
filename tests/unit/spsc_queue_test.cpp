// SpscQueue: FIFO order, capacity, wrap-around, and a two-thread order stress test.
#include "flight/rt/spsc_queue.hpp"

#include <atomic>
#include <cstdint>
#include <thread>
#include <gtest/gtest.h>

namespace frt = flight::rt;

namespace {

TEST(SpscQueue, EmptyPopFails) {
  frt::SpscQueue<int, 4> q;
  int v = 5;
  EXPECT_FALSE(q.try_pop(v));
  EXPECT_EQ(v, 5);
}

TEST(SpscQueue, FifoOrderAndFullQueueRefuses) {
  frt::SpscQueue<int, 8> q;
  for (int i = 1; i <= 8; ++i) EXPECT_TRUE(q.try_push(i)) << i;
  EXPECT_FALSE(q.try_push(9));  // full: dropped, not overwriting the oldest
  int v = 0;
  for (int i = 1; i <= 8; ++i) {
    ASSERT_TRUE(q.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(q.try_pop(v));
}

// Indices keep counting past N; the ring must wrap correctly many times over, at every fill level.
TEST(SpscQueue, WrapsAround) {
  frt::SpscQueue<uint32_t, 4> q;
  uint32_t next_in = 0, next_out = 0;
  for (int round = 0; round < 1000; ++round) {
    const int fill = round % 5;  // 0..4 items in flight
    for (int k = 0; k < fill; ++k) ASSERT_TRUE(q.try_push(next_in++));
    if (fill == 4) {
      EXPECT_FALSE(q.try_push(12345));
    }
    uint32_t v = 0;
    while (q.try_pop(v)) EXPECT_EQ(v, next_out++);
  }
  EXPECT_EQ(next_in, next_out);
}

// One producer, one consumer, a small queue so that it runs full and empty often: every value
// arrives exactly once and in order.
TEST(SpscQueue, TwoThreadOrderStress) {
  constexpr uint64_t kN = 1'000'000;
  frt::SpscQueue<uint64_t, 64> q;
  std::atomic<uint64_t> refused{0};
  std::thread producer([&] {
    uint64_t local_refused = 0;
    for (uint64_t i = 1; i <= kN; ++i)
      while (!q.try_push(i)) {
        ++local_refused;
        std::this_thread::yield();
      }
    refused.store(local_refused);
  });
  uint64_t expected = 1, out_of_order = 0, v = 0;
  while (expected <= kN) {
    if (!q.try_pop(v)) continue;
    if (v != expected) ++out_of_order;
    expected = v + 1;
  }
  producer.join();
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(expected, kN + 1);
  EXPECT_FALSE(q.try_pop(v));
}

}  // namespace
