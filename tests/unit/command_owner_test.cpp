// The motors' side of one vehicle, one controller (lib/dds command_owner.hpp): the first flightd
// heard owns the motors while it keeps commanding; another one's commands are dropped; an owner
// silent for the lease is replaced (a flightd restarted after a crash takes over).
#include <gtest/gtest.h>

#include "flight/dds/command_owner.hpp"

using flight::dds::CommandOwner;

namespace {
constexpr int64_t kMs = 1'000'000;
}

TEST(CommandOwner, TheFirstControllerOwnsTheMotorsAndASecondIsIgnored) {
  CommandOwner o(500 * kMs);
  EXPECT_TRUE(o.accept(0xA, 0));
  for (int k = 1; k <= 100; ++k) {
    EXPECT_TRUE(o.accept(0xA, k * 2 * kMs));
    EXPECT_FALSE(o.accept(0xB, k * 2 * kMs + kMs)) << "cycle " << k;
  }
  EXPECT_EQ(o.owner(), 0xAu);
  EXPECT_EQ(o.rejected(), 100u);
  EXPECT_EQ(o.handovers(), 0u);
}

TEST(CommandOwner, AnOwnerSilentForTheLeaseIsReplaced) {
  CommandOwner o(500 * kMs);
  ASSERT_TRUE(o.accept(0xA, 1000 * kMs));
  EXPECT_FALSE(o.accept(0xB, 1400 * kMs)) << "within the lease";
  EXPECT_TRUE(o.accept(0xB, 1501 * kMs)) << "past it";
  EXPECT_EQ(o.owner(), 0xBu);
  EXPECT_EQ(o.handovers(), 1u);
  EXPECT_FALSE(o.accept(0xA, 1502 * kMs)) << "the old owner back is a second controller now";
}

TEST(CommandOwner, AnUnidentifiedWriterIsObeyedOnlyWithoutAnOwner) {
  CommandOwner o;
  EXPECT_TRUE(o.accept(0, 0));
  EXPECT_TRUE(o.accept(0, kMs));
  EXPECT_TRUE(o.accept(0xA, 2 * kMs));
  EXPECT_FALSE(o.accept(0, 3 * kMs));
}

TEST(CommandOwner, AnOldStampDoesNotExtendTheLease) {
  // Commands can arrive out of order (a re-sent lockstep step): the lease runs from the newest.
  CommandOwner o(500 * kMs);
  ASSERT_TRUE(o.accept(0xA, 1000 * kMs));
  ASSERT_TRUE(o.accept(0xA, 900 * kMs));
  EXPECT_TRUE(o.accept(0xB, 1501 * kMs));
}

TEST(CommandOwner, InLockstepAnOwnerSilentOnTheReceiversClockLapsesThoughItsStampStandsStill) {
  // Simulated time waits for the command: a flightd that died leaves its last stamp the newest
  // one for ever. Its successor's commands carry that same step's stamp.
  CommandOwner o(500 * kMs);
  ASSERT_TRUE(o.accept(0xA, 6000 * kMs, 100'000 * kMs));
  EXPECT_FALSE(o.accept(0xB, 6000 * kMs, 100'400 * kMs)) << "silent for less than the lease";
  EXPECT_TRUE(o.accept(0xB, 6000 * kMs, 100'501 * kMs)) << "silent for longer";
  EXPECT_EQ(o.handovers(), 1u);
  // The new owner keeps answering every step: the old one, back, is a second controller.
  EXPECT_TRUE(o.accept(0xB, 6002 * kMs, 100'502 * kMs));
  EXPECT_FALSE(o.accept(0xA, 6004 * kMs, 100'503 * kMs));
}
