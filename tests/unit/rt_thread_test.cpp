// RT helpers: the monotonic clock and absolute sleeps. SCHED_FIFO depends on the machine's
// privileges, so only its reporting is checked; mlockall is left alone (it would lock the test).
#include "flight/rt/rt_thread.hpp"

#include <cstdint>
#include <string>
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

namespace frt = flight::rt;

namespace {

TEST(RtThread, MonotonicNeverGoesBack) {
  int64_t last = frt::monotonic_ns();
  ASSERT_GT(last, 0);
  for (int i = 0; i < 100000; ++i) {
    const int64_t now = frt::monotonic_ns();
    ASSERT_GE(now, last);
    last = now;
  }
}

// An absolute sleep never wakes before its deadline (it may wake later on a loaded machine).
TEST(RtThread, SleepUntilDoesNotWakeEarly) {
  for (int i = 0; i < 20; ++i) {
    const int64_t deadline = frt::monotonic_ns() + 1'000'000;  // 1 ms
    frt::sleep_until_ns(deadline);
    EXPECT_GE(frt::monotonic_ns(), deadline);
  }
  // A deadline in the past returns at once.
  const int64_t t0 = frt::monotonic_ns();
  frt::sleep_until_ns(t0 - 1'000'000'000);
  EXPECT_LT(frt::monotonic_ns() - t0, 500'000'000);
}

// Whatever the privileges, each call says what happened.
TEST(RtThread, SetupCallsReportTheirOutcome) {
  EXPECT_TRUE(frt::set_thread_affinity(-1).ok);
  // Pin to a CPU this process may use, check, and restore the original mask.
  cpu_set_t saved;
  ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(saved), &saved), 0);
  int cpu = 0;
  while (!CPU_ISSET(cpu, &saved)) ++cpu;
  const auto aff = frt::set_thread_affinity(cpu);
  EXPECT_TRUE(aff.ok) << aff.message;
  cpu_set_t now;
  ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(now), &now), 0);
  EXPECT_EQ(CPU_COUNT(&now), 1);
  EXPECT_TRUE(CPU_ISSET(cpu, &now));
  ASSERT_EQ(pthread_setaffinity_np(pthread_self(), sizeof(saved), &saved), 0);
  const auto bad = frt::configure_sched_fifo(1000);  // outside 1..99: always refused
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.message.find("1000"), std::string::npos) << bad.message;
  frt::prefault_stack(64 * 1024);
}

}  // namespace
