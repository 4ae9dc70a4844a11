// ControllerSwitch on its own, with real plugins and no threads: the switch cycle repeats the
// output in force exactly and the difference fades out; a candidate that fails its shadow run is
// refused before it flies; a new controller that goes bad is rolled back to the previous one;
// every instance the switch stops using is handed back exactly once.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <set>

#include "controller_switch.hpp"
#include "fault_util.hpp"
#include "flight/model/vehicle_model.hpp"
#include "plugin_loader.hpp"

using flight::daemon::ControllerSwitch;
using flight::daemon::LoadedPlugin;
using flight::daemon::SwapPolicy;
using flight::daemon::SwapReport;
using flight::daemon::SwapResult;
using flight::faults::contains;

namespace {

constexpr double kPeriod = 0.002;

std::unique_ptr<LoadedPlugin> load(const std::string& path) {
  static const flight::model::VehicleModel vehicle;
  std::string err;
  auto p = flight::daemon::load_plugin(path, {}, flight::daemon::to_abi(vehicle), "", kPeriod, err);
  EXPECT_TRUE(p) << err;
  return p;
}

// Hovering 2 cm below a 1 m reference, at rest: every controller answers with thrust near hover.
flight_plugin_input hover_input(int64_t cycle) {
  flight_plugin_input in{};
  in.struct_size = sizeof(in);
  in.flags = FLIGHT_INPUT_ARMED;
  in.stamp_ns = cycle * 2'000'000;
  in.dt_s = kPeriod;
  in.position_m[2] = 0.98;
  in.ref_position_m[2] = 1.0;
  in.attitude_q[0] = 1.0;
  return in;
}

struct Flying {
  ControllerSwitch sw;
  flight_plugin_output applied{};
  int64_t cycle = 0;
  double ref_x = 0.0;  // where the reference is; the vehicle stays put (it is not simulated)
  explicit Flying(const SwapPolicy& p) : sw(p) {}
  flight_plugin_output step() {
    flight_plugin_output out{};
    flight_plugin_input in = hover_input(cycle);
    in.ref_position_m[0] = ref_x;
    sw.step(in, applied, out, cycle * 2'000'000);
    sw.shadow_step();  // as the loop does, once the output has gone out
    ++cycle;
    // As the core does: the output in force is the last usable one.
    bool finite = out.count == 4;
    for (uint32_t k = 0; k < out.count; ++k) finite = finite && std::isfinite(out.values[k]);
    if (finite) applied = out;
    return out;
  }
};

SwapPolicy quick() {
  SwapPolicy p;
  p.shadow_cycles = 20;
  p.blend_cycles = 50;
  p.window_cycles = 100;
  return p;
}

}  // namespace

TEST(ControllerSwitch, TheSwitchCycleRepeatsTheOutputInForceAndTheDifferenceFades) {
  auto pid = load(FLIGHT_PID_CASCADE_SO), lqr = load(FLIGHT_LQR_SO);
  Flying r(quick());
  r.sw.set_initial(pid.get());
  for (int i = 0; i < 200; ++i) r.step();
  ASSERT_TRUE(r.sw.offer(lqr.get(), quick(), 7));
  flight_plugin_output before{}, at{};
  for (int i = 0; i < 100 && r.sw.active() != lqr.get(); ++i) {
    before = r.applied;
    at = r.step();
  }
  ASSERT_EQ(r.sw.active(), lqr.get());
  EXPECT_EQ(r.sw.previous(), pid.get());
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(at.values[k], before.values[k]) << "value " << k;
  // Over the blend the output moves to the new law's, never by more than a small step a cycle.
  double worst = 0;
  for (int i = 0; i < 60; ++i) {
    const auto prev = r.applied;
    const auto now = r.step();
    worst = std::max(worst, std::abs(now.values[0] - prev.values[0]));
  }
  EXPECT_LT(worst, 0.01 * 9.81 * 1.0) << "thrust moved " << worst << " N in one cycle";
  SwapReport rep;
  ASSERT_TRUE(r.sw.pop_report(rep));
  EXPECT_EQ(rep.id, 7u);
  EXPECT_EQ(rep.result, SwapResult::switched);
  EXPECT_FALSE(rep.final);
  for (int i = 0; i < 100; ++i) r.step();
  ASSERT_TRUE(r.sw.pop_report(rep));
  EXPECT_TRUE(rep.final);
  EXPECT_EQ(rep.result, SwapResult::switched);
  const LoadedPlugin* gone = nullptr;
  EXPECT_FALSE(r.sw.pop_released(gone)) << "the previous controller stays warm";
}

TEST(ControllerSwitch, ACandidateThatFailsItsShadowRunNeverFlies) {
  auto pid = load(FLIGHT_PID_CASCADE_SO), bad = load(FLIGHT_FAULT_PLUGIN_DIR "/nan_later.so");
  SwapPolicy p = quick();
  p.shadow_cycles = 2000;  // longer than nan_later's 2 s of good behaviour
  Flying r(p);
  r.sw.set_initial(pid.get());
  ASSERT_TRUE(r.sw.offer(bad.get(), p, 3));
  for (int i = 0; i < 1200; ++i) r.step();
  EXPECT_EQ(r.sw.active(), pid.get());
  EXPECT_FALSE(r.sw.busy());
  SwapReport rep;
  ASSERT_TRUE(r.sw.pop_report(rep));
  EXPECT_EQ(rep.result, SwapResult::refused);
  EXPECT_TRUE(contains(rep.reason, "shadow run: non-finite"));
  const LoadedPlugin* gone = nullptr;
  ASSERT_TRUE(r.sw.pop_released(gone));
  EXPECT_EQ(gone, bad.get());
  EXPECT_FALSE(r.sw.pop_released(gone));
}

TEST(ControllerSwitch, TheCandidateStepsOnlyAfterTheOutputAndOnlyItsShadowStepsCount) {
  // step() is the path to the actuators: it never runs the candidate. Without shadow_step() a
  // shadow run makes no progress (no switch, no verdict); with it, the candidate that turns
  // non-finite is refused as before, and its step() time is in the report.
  auto pid = load(FLIGHT_PID_CASCADE_SO), bad = load(FLIGHT_FAULT_PLUGIN_DIR "/nan_later.so");
  SwapPolicy p = quick();
  p.shadow_cycles = 2000;
  ControllerSwitch sw(p);
  sw.set_initial(pid.get());
  ASSERT_TRUE(sw.offer(bad.get(), p, 5));
  flight_plugin_output applied{}, out{};
  for (int64_t c = 0; c < 3000; ++c) {
    const auto in = hover_input(c);
    sw.step(in, applied, out, c * 2'000'000);
    applied = out;
  }
  EXPECT_TRUE(sw.busy()) << "the shadow run moved on without shadow steps";
  EXPECT_EQ(sw.active(), pid.get());
  SwapReport rep;
  EXPECT_FALSE(sw.pop_report(rep));
  for (int64_t c = 3000; c < 6000 && sw.busy(); ++c) {
    const auto in = hover_input(c);
    sw.step(in, applied, out, c * 2'000'000);
    applied = out;
    sw.shadow_step();
    sw.shadow_step();  // a second call in the same cycle steps nothing
  }
  EXPECT_FALSE(sw.busy());
  EXPECT_EQ(sw.active(), pid.get());
  ASSERT_TRUE(sw.pop_report(rep));
  EXPECT_EQ(rep.result, SwapResult::refused);
  EXPECT_TRUE(contains(rep.reason, "shadow run: non-finite")) << rep.reason;
  EXPECT_GT(rep.shadow_step_max_us, 0.0);
}

TEST(ControllerSwitch, ANewControllerThatGoesBadIsRolledBackBumplessly) {
  auto pid = load(FLIGHT_PID_CASCADE_SO), bad = load(FLIGHT_FAULT_PLUGIN_DIR "/nan_later.so");
  SwapPolicy p = quick();
  p.window_cycles = 3000;
  Flying r(p);
  r.sw.set_initial(pid.get());
  for (int i = 0; i < 100; ++i) r.step();
  ASSERT_TRUE(r.sw.offer(bad.get(), p, 4));
  int unusable = 0;
  for (int i = 0; i < 1500; ++i) {
    const auto out = r.step();
    bool finite = out.count == 4;
    for (uint32_t k = 0; k < out.count; ++k) finite = finite && std::isfinite(out.values[k]);
    unusable += !finite;
  }
  EXPECT_EQ(r.sw.active(), pid.get());
  EXPECT_EQ(r.sw.previous(), nullptr);
  // The switch gives up after max_bad_cycles, before the core's failsafe count of 5.
  EXPECT_LT(unusable, 5);
  SwapReport rep;
  ASSERT_TRUE(r.sw.pop_report(rep));  // switched
  ASSERT_TRUE(r.sw.pop_report(rep));  // rolled back
  EXPECT_EQ(rep.result, SwapResult::rolled_back);
  EXPECT_TRUE(rep.final);
  EXPECT_TRUE(contains(rep.reason, "non-finite"));
  const LoadedPlugin* gone = nullptr;
  ASSERT_TRUE(r.sw.pop_released(gone));
  EXPECT_EQ(gone, bad.get());
}

TEST(ControllerSwitch, OneSwapAtATime) {
  auto pid = load(FLIGHT_PID_CASCADE_SO), a = load(FLIGHT_LQR_SO), b = load(FLIGHT_LQR_SO);
  Flying r(quick());
  r.sw.set_initial(pid.get());
  ASSERT_TRUE(r.sw.offer(a.get(), quick(), 1));
  EXPECT_FALSE(r.sw.offer(b.get(), quick(), 2));
  SwapReport rep;
  ASSERT_TRUE(r.sw.pop_report(rep));
  EXPECT_EQ(rep.id, 2u);
  EXPECT_EQ(rep.result, SwapResult::refused);
  const LoadedPlugin* gone = nullptr;
  ASSERT_TRUE(r.sw.pop_released(gone));
  EXPECT_EQ(gone, b.get());
}

TEST(ControllerSwitch, OnTheGroundTheCandidateTakesOverAtOnceAndIsWatchedWhenItFlies) {
  auto pid = load(FLIGHT_PID_CASCADE_SO), lqr = load(FLIGHT_LQR_SO);
  Flying r(quick());
  r.sw.set_initial(pid.get());
  ASSERT_TRUE(r.sw.offer(lqr.get(), quick(), 1));
  r.sw.idle(0);
  EXPECT_EQ(r.sw.active(), lqr.get());
  SwapReport rep;
  ASSERT_TRUE(r.sw.pop_report(rep));
  EXPECT_EQ(rep.result, SwapResult::switched);
  EXPECT_FALSE(rep.final) << "not judged yet: it has not flown";
  EXPECT_TRUE(contains(rep.reason, "not flying"));
  // It flies: the controller before it takes the shadow run, then the switch and the window.
  r.step();
  EXPECT_EQ(r.sw.active(), pid.get());
  EXPECT_EQ(r.sw.candidate(), lqr.get());
  for (int i = 0; i < 25; ++i) r.step();
  EXPECT_EQ(r.sw.active(), lqr.get());
  ASSERT_TRUE(r.sw.pop_report(rep));
  EXPECT_FALSE(rep.final);
  for (int i = 0; i < 120; ++i) r.step();
  ASSERT_TRUE(r.sw.pop_report(rep));
  EXPECT_TRUE(rep.final);
  EXPECT_EQ(rep.result, SwapResult::switched);
}

TEST(ControllerSwitch, ABadControllerSwappedInOnTheGroundIsRefusedOnceItFlies) {
  auto pid = load(FLIGHT_PID_CASCADE_SO), liar = load(std::string(FLIGHT_FAULT_PLUGIN_DIR) + "/nan_output.so");
  Flying r(quick());
  r.sw.set_initial(pid.get());
  ASSERT_TRUE(r.sw.offer(liar.get(), quick(), 1));
  r.sw.idle(0);
  SwapReport rep;
  ASSERT_TRUE(r.sw.pop_report(rep));
  for (int i = 0; i < 50; ++i) {
    const auto out = r.step();
    for (uint32_t k = 0; k < out.count; ++k) ASSERT_TRUE(std::isfinite(out.values[k])) << "cycle " << i;
  }
  EXPECT_EQ(r.sw.active(), pid.get());
  ASSERT_TRUE(r.sw.pop_report(rep));
  EXPECT_EQ(rep.result, SwapResult::refused);
  EXPECT_TRUE(contains(rep.reason, "shadow run"));
}

TEST(ControllerSwitch, TheFirstControllerSwappedOnTheGroundWithNothingBeforeItIsFinalAtOnce) {
  auto lqr = load(FLIGHT_LQR_SO);
  ControllerSwitch sw(quick());
  ASSERT_TRUE(sw.offer(lqr.get(), quick(), 1));
  sw.idle(0);
  EXPECT_EQ(sw.active(), lqr.get());
  SwapReport rep;
  ASSERT_TRUE(sw.pop_report(rep));
  EXPECT_TRUE(rep.final);
}

// A tracking error that jumps (a step of the reference just after the switch) is no reason to
// roll back; one that keeps growing is.
TEST(ControllerSwitch, AReferenceStepIsNotMistakenForDivergence) {
  auto pid = load(FLIGHT_PID_CASCADE_SO), lqr = load(FLIGHT_LQR_SO);
  SwapPolicy p = quick();
  p.window_cycles = 1000;
  Flying r(p);
  r.sw.set_initial(pid.get());
  ASSERT_TRUE(r.sw.offer(lqr.get(), p, 1));
  for (int i = 0; i < 30; ++i) r.step();
  ASSERT_EQ(r.sw.active(), lqr.get());
  r.ref_x = 1.0;  // 1 m away at once: twice the allowed growth
  for (int i = 0; i < 1000; ++i) r.step();
  EXPECT_EQ(r.sw.active(), lqr.get());
  SwapReport rep;
  while (r.sw.pop_report(rep)) EXPECT_NE(rep.result, SwapResult::rolled_back) << rep.reason;
}

TEST(ControllerSwitch, AGrowingTrackingErrorRollsBack) {
  auto pid = load(FLIGHT_PID_CASCADE_SO), lqr = load(FLIGHT_LQR_SO);
  SwapPolicy p = quick();
  p.window_cycles = 2000;
  Flying r(p);
  r.sw.set_initial(pid.get());
  ASSERT_TRUE(r.sw.offer(lqr.get(), p, 1));
  for (int i = 0; i < 30; ++i) r.step();
  ASSERT_EQ(r.sw.active(), lqr.get());
  for (int i = 0; i < 2000 && r.sw.active() == lqr.get(); ++i) {
    r.ref_x += 0.3 * 0.002;  // the vehicle falls behind at 0.3 m/s
    r.step();
  }
  EXPECT_EQ(r.sw.active(), pid.get());
  SwapReport rep, last;
  while (r.sw.pop_report(rep)) last = rep;
  EXPECT_EQ(last.result, SwapResult::rolled_back);
  EXPECT_TRUE(contains(last.reason, "tracking error grew"));
}
