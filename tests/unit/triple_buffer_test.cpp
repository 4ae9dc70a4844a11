// TripleBuffer: latest-value handoff, single-thread semantics and a two-thread stress test.
#include "flight/rt/triple_buffer.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>
#include <gtest/gtest.h>

namespace frt = flight::rt;

namespace {

TEST(TripleBuffer, NothingToReadBeforeFirstWrite) {
  frt::TripleBuffer<int> tb;
  int v = 42;
  EXPECT_FALSE(tb.has_value());
  EXPECT_FALSE(tb.read(v));
  EXPECT_EQ(v, 0);  // value-initialised slot, never garbage
}

TEST(TripleBuffer, ReadReturnsFalseWhenNothingNew) {
  frt::TripleBuffer<int> tb;
  tb.write(7);
  EXPECT_TRUE(tb.has_value());
  int v = 0;
  EXPECT_TRUE(tb.read(v));
  EXPECT_EQ(v, 7);
  v = -1;
  EXPECT_FALSE(tb.read(v));
  EXPECT_EQ(v, 7);  // still hands out the last value
  EXPECT_FALSE(tb.read(v));
}

// Several writes between two reads: the reader gets the newest, once.
TEST(TripleBuffer, NewestValueWins) {
  frt::TripleBuffer<int> tb;
  int v = 0;
  for (int round = 0; round < 10; ++round) {  // cycles the slot indices through every permutation
    for (int k = 1; k <= round % 4 + 1; ++k) tb.write(round * 100 + k);
    ASSERT_TRUE(tb.read(v));
    EXPECT_EQ(v, round * 100 + round % 4 + 1);
    EXPECT_FALSE(tb.read(v));
  }
}

// A value spread over a cache line; a torn copy would show differing words.
struct Stamp {
  std::array<uint64_t, 8> words;
};

// Writer publishes 1..N as fast as it can while the reader polls. The reader must never see a
// torn value, and the sequence it sees must strictly increase and end with N.
TEST(TripleBuffer, TwoThreadStressNoTearingNoGoingBack) {
  constexpr uint64_t kN = 1'000'000;
  frt::TripleBuffer<Stamp> tb;
  std::atomic<bool> go{false};
  std::thread writer([&] {
    while (!go.load(std::memory_order_acquire)) {
    }
    for (uint64_t i = 1; i <= kN; ++i) {
      Stamp s;
      s.words.fill(i);
      tb.write(s);
    }
  });
  uint64_t last = 0, fresh_reads = 0, torn = 0, backwards = 0, repeats = 0;
  go.store(true, std::memory_order_release);
  Stamp s{};
  while (last < kN) {
    const bool fresh = tb.read(s);
    const uint64_t v = s.words[0];
    for (uint64_t w : s.words)
      if (w != v) ++torn;
    if (fresh) {
      ++fresh_reads;
      if (v < last) ++backwards;
      if (v == last) ++repeats;  // "new" must really be new
      last = v;
    } else if (v != last) {
      ++backwards;  // a stale read must hand back the previous value
    }
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(repeats, 0u);
  EXPECT_EQ(last, kN);
  EXPECT_GT(fresh_reads, 0u);
  EXPECT_FALSE(tb.read(s));
}

}  // namespace
