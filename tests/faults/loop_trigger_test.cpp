// `trigger: estimate`: the rule (EstimateTrigger, driven with made-up times, so exact) and the
// real-time loop that sleeps on it (ControlLoop, real threads and clock, so only counts and
// generous bounds: these machines are shared and noisy).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "control_loop.hpp"
#include "flight/rt/rt_thread.hpp"
#include "plugin_loader.hpp"
#include "loop_trigger.hpp"

namespace {

using flight::daemon::ControlLoop;
using flight::daemon::DaemonConfig;
using flight::daemon::Estimate;
using flight::daemon::EstimateTrigger;
using flight::daemon::LoopSnapshot;
using flight::daemon::LoopTrigger;
using flight::daemon::PublishItem;
using Reason = EstimateTrigger::Reason;

constexpr int64_t kP = 2'000'000;  // 500 Hz
constexpr int64_t kMs = 1'000'000;

TEST(LoopTriggerConfig, TheKeyParsesDefaultsToTimerAndRejectsOtherValues) {
  using flight::daemon::load_config;
  const auto dir = std::filesystem::temp_directory_path() / ("loop-trigger-config-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "flightd.yaml").string();
  auto load = [&](const std::string& text, DaemonConfig& c) {
    std::ofstream(file) << text;
    return load_config(file, c);
  };
  DaemonConfig c;
  ASSERT_EQ(load("loop_rate_hz: 500\n", c), "");
  EXPECT_EQ(c.trigger, LoopTrigger::timer);
  ASSERT_EQ(load("trigger: estimate\n", c), "");
  EXPECT_EQ(c.trigger, LoopTrigger::estimate);
  EXPECT_NE(load("trigger: sometimes\n", c).find("trigger must be timer or estimate"), std::string::npos);
  // The shipped files fly the faster path: a cycle per estimate.
  ASSERT_EQ(load_config(FLIGHT_SOURCE_DIR "/deploy/config/flightd.yaml", c), "");
  EXPECT_EQ(c.trigger, LoopTrigger::estimate);
  ASSERT_EQ(load_config(FLIGHT_SOURCE_DIR "/deploy/etc/flightd.yaml", c), "");
  EXPECT_EQ(c.trigger, LoopTrigger::estimate);
  std::filesystem::remove_all(dir);
}

TEST(EstimateTrigger, AnEstimateWithANewMocapSampleRunsACycleAtOnce) {
  EstimateTrigger t(kP);
  t.start(0);
  t.on_estimate(1'300'000, 5);
  const auto d = t.next();
  EXPECT_EQ(d.reason, Reason::mocap);
  EXPECT_EQ(d.at_ns, 1'300'000);  // not the slot at 2 ms
}

TEST(EstimateTrigger, NoTwoCyclesCloserThanHalfAPeriod) {
  EstimateTrigger t(kP);
  t.start(0);
  t.on_estimate(1'300'000, 5);
  t.ran(t.next(), 1'300'000);
  t.on_estimate(1'400'000, 6);  // the next mocap sample right behind
  const auto d = t.next();
  EXPECT_EQ(d.reason, Reason::mocap);
  EXPECT_EQ(d.at_ns, 1'300'000 + kP / 2);
}

TEST(EstimateTrigger, AnEstimateWithoutNewMocapWaitsForItsSlot) {
  EstimateTrigger t(kP);
  t.start(0);
  t.on_estimate(500'000, 0);
  auto d = t.next();
  EXPECT_EQ(d.reason, Reason::estimate);
  EXPECT_EQ(d.at_ns, kP);
  t.ran(d, kP);
  t.on_estimate(kP + 2 * kP / 5 + kP, 0);  // late for the slot at 4 ms: runs at its arrival
  d = t.next();
  EXPECT_EQ(d.at_ns, kP + 2 * kP / 5 + kP);
  t.ran(d, d.at_ns);
  // The grid stays where it was (6 ms), rather than following the late estimate.
  t.on_estimate(5 * kMs, 0);
  EXPECT_EQ(t.next().at_ns, 6 * kMs);
}

TEST(EstimateTrigger, WithoutEstimatesTheTimeoutRunsACyclePerPeriod) {
  EstimateTrigger t(kP);
  t.start(0);
  int64_t prev = 0;
  for (int k = 0; k < 10; ++k) {
    const auto d = t.next();
    EXPECT_EQ(d.reason, Reason::timeout);
    EXPECT_EQ(d.at_ns - prev, k == 0 ? kP + kP / 2 : kP) << k;
    prev = d.at_ns;
    t.ran(d, d.at_ns);
  }
}

// The estimator's stream: an estimate on every IMU sample (at the loop rate) and one more on every
// mocap sample, a DDS hop after the IMU one of the same step, with jitter.
struct Stream {
  struct Post {
    int64_t t_ns;
    int64_t mocap_ns;
  };
  std::vector<Post> posts;
  Stream(int64_t imu_period_ns, int mocap_every, double seconds, int64_t hop_ns, int64_t jitter_ns) {
    int64_t mocap = 0;
    uint32_t lcg = 12345;
    const auto n = static_cast<int64_t>(seconds * 1e9) / imu_period_ns;
    for (int64_t k = 1; k <= n; ++k) {
      const int64_t t = k * imu_period_ns;
      posts.push_back({t, mocap});
      if (k % mocap_every == 0) {
        lcg = lcg * 1664525u + 1013904223u;
        const auto j = static_cast<int64_t>(lcg >> 8) % (2 * jitter_ns + 1) - jitter_ns;
        mocap = t;
        posts.push_back({t + hop_ns + j, mocap});
      }
    }
    std::sort(posts.begin(), posts.end(), [](const Post& a, const Post& b) { return a.t_ns < b.t_ns; });
  }
};

struct Flown {
  std::vector<int64_t> cycles;
  std::vector<int64_t> mocap_wait_ns;  // mocap estimate posted -> the first cycle on it
  int timeouts = 0;
};

Flown fly(const Stream& s, int64_t period_ns) {
  EstimateTrigger t(period_ns);
  t.start(0);
  Flown f;
  int64_t used_mocap = 0, pending_mocap = 0, mocap_post = -1;
  size_t i = 0;
  const int64_t end = s.posts.back().t_ns;
  while (true) {
    const auto d = t.next();
    if (i < s.posts.size() && s.posts[i].t_ns <= d.at_ns) {
      t.on_estimate(s.posts[i].t_ns, s.posts[i].mocap_ns);
      if (s.posts[i].mocap_ns > pending_mocap) {
        pending_mocap = s.posts[i].mocap_ns;
        mocap_post = s.posts[i].t_ns;
      }
      ++i;
      continue;
    }
    if (d.at_ns > end) break;
    f.cycles.push_back(d.at_ns);
    if (d.reason == Reason::timeout) ++f.timeouts;
    if (pending_mocap > used_mocap) {
      f.mocap_wait_ns.push_back(d.at_ns - mocap_post);
      used_mocap = pending_mocap;
    }
    t.ran(d, d.at_ns);
  }
  return f;
}

TEST(EstimateTrigger, OnTheEstimatorsStreamOneCyclePerPeriodAndMocapAtOnce) {
  // 500 Hz IMU, 100 Hz mocap arriving 0.2 +- 0.15 ms after its step's IMU estimate, 20 s.
  const Stream s(kP, 5, 20.0, 200'000, 150'000);
  const Flown f = fly(s, kP);
  const auto expected = static_cast<double>(20.0 / 0.002);
  EXPECT_NEAR(static_cast<double>(f.cycles.size()), expected, 0.01 * expected);
  int64_t min_gap = kP, max_gap = 0;
  for (size_t k = 1; k < f.cycles.size(); ++k) {
    min_gap = std::min(min_gap, f.cycles[k] - f.cycles[k - 1]);
    max_gap = std::max(max_gap, f.cycles[k] - f.cycles[k - 1]);
  }
  EXPECT_GE(min_gap, kP / 2);
  EXPECT_LE(max_gap, kP + kP / 4 + 1);
  EXPECT_EQ(f.timeouts, 0);
  // Every mocap sample after the first re-anchoring is used at its arrival.
  ASSERT_GT(f.mocap_wait_ns.size(), 1900u);
  const auto waited = std::count_if(f.mocap_wait_ns.begin() + 2, f.mocap_wait_ns.end(), [](int64_t w) { return w != 0; });
  EXPECT_EQ(waited, 0);
}

TEST(EstimateTrigger, AFasterImuDoesNotRaiseTheLoopRate) {
  // 1 kHz IMU, 100 Hz mocap, loop at 500 Hz.
  const Stream s(kP / 2, 10, 10.0, 200'000, 150'000);
  const Flown f = fly(s, kP);
  const double expected = 10.0 / 0.002;
  EXPECT_NEAR(static_cast<double>(f.cycles.size()), expected, 0.01 * expected);
  EXPECT_EQ(f.timeouts, 0);
}

TEST(EstimateTrigger, ALostEstimateCostsOneTimeoutCycle) {
  Stream s(kP, 5, 1.0, 200'000, 0);
  // Drop the IMU estimate of 0.5 s (a step without mocap).
  s.posts.erase(std::remove_if(s.posts.begin(), s.posts.end(), [](const Stream::Post& p) { return p.t_ns == 251 * kP; }),
                s.posts.end());
  const Flown f = fly(s, kP);
  EXPECT_EQ(f.timeouts, 1);
  EXPECT_NEAR(static_cast<double>(f.cycles.size()), 500.0, 5.0);
}

// The real loop, in real time with the estimate trigger and no controller (it stays disarmed;
// the cycle, its timing and its counters are the same).
struct Loop {
  DaemonConfig cfg;
  flight::model::VehicleModel vehicle;
  std::mutex m;
  std::vector<PublishItem> items;
  std::unique_ptr<ControlLoop> loop;
  explicit Loop(double rate_hz) {
    cfg.trigger = LoopTrigger::estimate;
    cfg.loop_rate_hz = rate_hz;
    cfg.status_rate_hz = 10;
    cfg.lock_memory = false;
    loop = std::make_unique<ControlLoop>(
        cfg, vehicle, nullptr,
        [this](const PublishItem& it) {
          std::lock_guard<std::mutex> l(m);
          items.push_back(it);
        },
        [](const LoopSnapshot&) {});
  }
  ~Loop() { loop->stop(); }
  std::vector<PublishItem> sent() {
    std::lock_guard<std::mutex> l(m);
    return items;
  }
  // The snapshot reaches the status side through the publisher thread: wait for one this recent.
  LoopSnapshot snapshot_after(uint64_t cycles) {
    for (int i = 0; i < 200; ++i) {
      const auto s = loop->snapshot();
      if (s.core.cycles >= cycles) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return loop->snapshot();
  }
};

Estimate estimate(int64_t now, int64_t mocap) {
  Estimate e;
  e.stamp_ns = e.sample_stamp_ns = e.received_ns = now;
  e.mocap_sample_stamp_ns = mocap;
  return e;
}

TEST(EstimateTriggeredLoop, WhenEstimatesStopTimeoutsRunTheCyclesAndAreCounted) {
  Loop l(100.0);
  l.loop->start();
  // One estimate, then none: every later cycle is a timeout. (Before the first estimate nothing
  // counts: a stream that has not started is not late.)
  l.loop->on_estimate(estimate(flight::rt::monotonic_ns(), 1));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto s = l.snapshot_after(16);
  l.loop->stop();
  // About 50 in 0.5 s; a descheduled VM makes it fewer, never more.
  EXPECT_GE(s.core.cycles, 16u);
  EXPECT_LE(s.core.cycles, 60u);
  EXPECT_GE(s.trigger_timeouts + 5, s.core.cycles) << "all but the estimate's own cycle (and any before it)";
  EXPECT_LT(s.trigger_timeouts, s.core.cycles);
  EXPECT_EQ(s.sensor_to_actuator.count(), 1u);
}

TEST(EstimateTriggeredLoop, BeforeTheFirstEstimateNoTimeoutIsCounted) {
  Loop l(100.0);
  l.loop->start();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto s = l.snapshot_after(8);
  l.loop->stop();
  EXPECT_GE(s.core.cycles, 8u) << "the loop runs without estimates (the failsafe needs its cycles)";
  EXPECT_EQ(s.trigger_timeouts, 0u);
}

TEST(EstimateTriggeredLoop, AMocapEstimateGetsItsOwnCyclePromptly) {
  // 50 Hz, so that a timer's phase (uniform over 20 ms) and a prompt wake-up (well under 5 ms)
  // are far apart; the feeder sends the estimator's pattern: an IMU estimate every period, and
  // a mocap one 0.3 ms after every second of them.
  Loop l(50.0);
  l.loop->start();
  constexpr int64_t kPeriod = 20'000'000;
  std::vector<int64_t> mocap_posts;  // when each mocap estimate was handed over
  int64_t mocap = 0;
  int64_t t = flight::rt::monotonic_ns() + kPeriod;
  for (int k = 1; k <= 100; ++k, t += kPeriod) {
    flight::rt::sleep_until_ns(t);
    l.loop->on_estimate(estimate(flight::rt::monotonic_ns(), mocap));
    if (k % 2 == 0) {
      flight::rt::sleep_until_ns(t + 300'000);
      mocap = t;
      const int64_t now = flight::rt::monotonic_ns();
      l.loop->on_estimate(estimate(now, mocap));
      mocap_posts.push_back(now);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto s = l.snapshot_after(80);
  l.loop->stop();
  const auto items = l.sent();
  // The first cycle that started after each mocap estimate was handed over.
  int prompt = 0;
  for (const int64_t posted : mocap_posts) {
    const auto it = std::find_if(items.begin(), items.end(), [&](const PublishItem& i) { return i.stamp_ns >= posted; });
    if (it != items.end() && it->stamp_ns - posted < 5'000'000) ++prompt;
  }
  // A 50 Hz timer would leave about a quarter of them within 5 ms.
  EXPECT_GE(prompt, 40) << "of " << mocap_posts.size() << " mocap estimates, cycles within 5 ms";
  // One cycle per period (100 periods of feeding), a few timeouts at most on a busy machine.
  EXPECT_GE(s.core.cycles, 80u);
  EXPECT_LE(s.core.cycles, 125u);
  EXPECT_LE(s.trigger_timeouts, 20u);
  EXPECT_GE(s.sensor_to_actuator.count(), 40u);
}

TEST(EstimateTriggeredLoop, AFloodOfEstimatesKeepsTheMinimumSpacing) {
  // Every estimate brings a new mocap sample, 10 kHz for 0.3 s: cycles still at least half a
  // period apart (their stamps are the instants they started).
  Loop l(500.0);
  l.loop->start();
  const int64_t start = flight::rt::monotonic_ns();
  int64_t mocap = 0;
  while (flight::rt::monotonic_ns() - start < 300'000'000) {
    const int64_t now = flight::rt::monotonic_ns();
    l.loop->on_estimate(estimate(now, ++mocap));
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  l.loop->stop();
  const auto items = l.sent();
  ASSERT_GT(items.size(), 20u);
  int64_t min_gap = INT64_MAX;
  for (size_t k = 1; k < items.size(); ++k) min_gap = std::min(min_gap, items[k].stamp_ns - items[k - 1].stamp_ns);
  EXPECT_GE(min_gap, 1'000'000);
  EXPECT_LE(items.size(), 320u);  // 0.3 s / 1 ms, and the loop's start and stop
}

}  // namespace
