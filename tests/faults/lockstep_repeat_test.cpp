// A lockstep step that comes again: the simulator sends a step a second time when its command did
// not come back (Fast DDS can lose a transient-local sample while a match forms). flightd must
// answer with the same command again and must not run a second cycle for it, or a lost sample
// would either stall the flight or make it depend on timing.
#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "control_loop.hpp"
#include "plugin_loader.hpp"

namespace {

using flight::daemon::ControlLoop;
using flight::daemon::DaemonConfig;
using flight::daemon::Estimate;
using flight::daemon::LoopSnapshot;
using flight::daemon::PublishItem;
using flight::daemon::TimeMode;

struct Sent {
  std::mutex m;
  std::vector<PublishItem> items;
  size_t count() {
    std::lock_guard<std::mutex> l(m);
    return items.size();
  }
};

Estimate estimate_at(uint64_t step) {
  Estimate e;
  e.step = step;
  e.stamp_ns = static_cast<int64_t>(step) * 2'000'000;
  e.sample_stamp_ns = e.stamp_ns;
  return e;
}

bool wait_for(Sent& s, size_t n) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (s.count() < n) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

struct LockstepLoop {
  DaemonConfig cfg;
  flight::model::VehicleModel vehicle;
  Sent sent;
  std::unique_ptr<ControlLoop> loop;
  LockstepLoop() {
    cfg.time_mode = TimeMode::lockstep;
    cfg.status_rate_hz = 50;
    loop = std::make_unique<ControlLoop>(
        cfg, vehicle, nullptr,
        [this](const PublishItem& it) {
          std::lock_guard<std::mutex> l(sent.m);
          sent.items.push_back(it);
        },
        [](const LoopSnapshot&) {});
    loop->start();
  }
  ~LockstepLoop() { loop->stop(); }
};

}  // namespace

TEST(LockstepRepeat, ARepeatedStepIsAnsweredAgainWithoutASecondCycle) {
  LockstepLoop l;
  l.loop->on_estimate(estimate_at(0));
  ASSERT_TRUE(wait_for(l.sent, 1));
  l.loop->on_estimate(estimate_at(0));
  ASSERT_TRUE(wait_for(l.sent, 2)) << "the repeated step got no answer";
  l.loop->on_estimate(estimate_at(1));
  ASSERT_TRUE(wait_for(l.sent, 3));
  l.loop->stop();

  std::lock_guard<std::mutex> g(l.sent.m);
  ASSERT_EQ(l.sent.items.size(), 3u);
  EXPECT_EQ(l.sent.items[0].step, 0u);
  EXPECT_EQ(l.sent.items[1].step, 0u);
  EXPECT_EQ(l.sent.items[1].stamp_ns, l.sent.items[0].stamp_ns) << "the answer must be the same command, not a new cycle";
  EXPECT_EQ(l.sent.items[2].step, 1u);
  EXPECT_EQ(l.loop->repeated_estimates(), 1u);
  EXPECT_EQ(l.loop->resent_commands(), 1u);
}

TEST(LockstepRepeat, AnOlderStepIsDroppedSilently) {
  LockstepLoop l;
  l.loop->on_estimate(estimate_at(0));
  l.loop->on_estimate(estimate_at(1));
  ASSERT_TRUE(wait_for(l.sent, 2));
  l.loop->on_estimate(estimate_at(0));  // long answered: nobody waits for it
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  l.loop->stop();
  EXPECT_EQ(l.sent.count(), 2u);
  EXPECT_EQ(l.loop->repeated_estimates(), 1u);
  EXPECT_EQ(l.loop->resent_commands(), 0u);
}
