// Every controller plugin in the build's plugin directory flies FlightCore::cycle (mission
// reference, plugin step, mixing, failsafe checks) for a 60 s mission without one allocation on
// the cycle's thread after warm-up, at 500 Hz and at seed 001's 35 ms. malloc and operator new
// are interposed, so allocations inside a plugin, in C or C++, are counted too. The same again
// with `trigger: estimate`: the cycles then run when EstimateTrigger says, on the estimator's
// stream (an estimate per period, a mocap one after every fifth), and its bookkeeping is counted too.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "flight/mission/attitude_steps.hpp"
#include "flight/mission/mission.hpp"
#include "flight_core.hpp"
#include "loop_trigger.hpp"
#include "plugin_loader.hpp"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);

namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
}  // namespace

extern "C" void* malloc(size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  if (g_counting) ++g_allocations;
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_realloc(p, n);
}
void* operator new(size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

using namespace flight::daemon;

namespace {

std::vector<std::string> plugins_in_build() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(FLIGHT_PLUGIN_BUILD_DIR))
    if (e.is_regular_file() && e.path().extension() == ".so") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

long allocations_over_mission(const std::string& path, double period_s, bool on_estimates, std::string& failure) {
  // The 2-DOF helicopter's plugins (heli*.so) fly its model and step file instead.
  const bool heli = std::filesystem::path(path).filename().string().rfind("heli", 0) == 0;
  flight::model::VehicleModel vehicle;
  if (heli) failure = flight::model::load_any_vehicle_model(FLIGHT_SOURCE_DIR "/deploy/models/heli2dof.yaml", vehicle);
  if (!failure.empty()) return -1;
  std::string err;
  auto plugin = load_plugin(path, PluginPolicy{}, to_abi(vehicle), "", period_s, err);
  if (!plugin) {
    failure = err;
    return -1;
  }
  flight::mission::Mission mission;
  flight::mission::AttitudeSteps steps;
  failure = heli ? flight::mission::AttitudeSteps::load(FLIGHT_SOURCE_DIR "/deploy/missions/heli2dof_steps.yaml", steps)
                 : flight::mission::Mission::load(FLIGHT_SOURCE_DIR "/deploy/missions/default.yaml", mission);
  if (!failure.empty()) return -1;
  // A second instance swapped in mid-flight: its shadow run, handover (called on the RT thread
  // at the switch) and the watched window must not allocate either.
  auto candidate = load_plugin(path, PluginPolicy{}, to_abi(vehicle), "", period_s, err);
  if (!candidate) {
    failure = err;
    return -1;
  }
  FlightCore core(vehicle, CoreConfig{});
  core.set_plugin(plugin.get());
  if (heli) core.set_autostart(&steps);
  else core.set_autostart(&mission);
  Estimate e;
  e.flags = kEstimateValid;
  const auto period = static_cast<int64_t>(period_s * 1e9);
  const int cycles = static_cast<int>(60.0 / period_s);
  long total = 0;
  // trigger: estimate. Estimates are handed over at k * period (and the mocap one of every fifth
  // a quarter period later); the cycle runs at the instant the trigger names.
  flight::daemon::EstimateTrigger trigger(period);
  trigger.start(0);
  int64_t next_imu = period, mocap_ns = 0, mocap_post = -1;
  auto next_cycle_at = [&]() -> int64_t {
    while (true) {
      const auto due = trigger.next();
      const int64_t post = mocap_post >= 0 && mocap_post < next_imu ? mocap_post : next_imu;
      if (post > due.at_ns) {
        trigger.ran(due, due.at_ns);
        return due.at_ns;
      }
      if (post == mocap_post) {
        mocap_ns = post;
        mocap_post = -1;
      } else {
        if ((next_imu / period) % 5 == 0) mocap_post = next_imu + period / 4;
        next_imu += period;
      }
      trigger.on_estimate(post, mocap_ns);
    }
  };
  for (int k = 0; k < cycles; ++k) {
    g_allocations = 0;
    g_counting = k >= 10;
    const int64_t now = on_estimates ? next_cycle_at() : k * period;
    g_counting = false;
    total += g_allocations;
    e.stamp_ns = now;
    e.mocap_sample_stamp_ns = mocap_ns;
    e.step = static_cast<uint64_t>(k);
    if (k == static_cast<int>(7.0 / period_s)) {
      // flightd's default timings (flightd.yaml swap:), all inside the mission's hover.
      SwapPolicy policy;
      policy.shadow_cycles = static_cast<int>(0.5 / period_s);
      policy.blend_cycles = static_cast<int>(0.2 / period_s);
      policy.window_cycles = static_cast<int>(3.0 / period_s);
      policy.motor_voltage = heli;
      policy.max_voltage_v = vehicle.heli.voltage_max_v;
      core.controller_switch().offer(candidate.get(), policy, 1);
    }
    g_allocations = 0;
    g_counting = k >= 10;
    const CycleOutput o = core.cycle(e.stamp_ns, &e);
    core.controller_switch().shadow_step();
    g_counting = false;
    total += g_allocations;
    // A vehicle that follows the reference exactly, so every phase of the mission runs.
    e.position_m = o.reference.position_m;
    if (heli) {
      const Eigen::Quaterniond q(Eigen::AngleAxisd(o.reference.yaw_rad, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(-o.reference.pitch_rad, Eigen::Vector3d::UnitY()));
      e.attitude_q = {q.w(), q.x(), q.y(), q.z()};
    }
  }
  if (!core.mission_complete()) failure = std::string("mission not complete: ") + core.last_event().text;
  if (core.plugin() != candidate.get()) failure = "the swap to a second instance did not happen";
  return total;
}

}  // namespace

TEST(PluginCycleNoAlloc, CounterSeesAnAllocation) {
  g_allocations = 0;
  g_counting = true;
  int* volatile p = new int(3);
  void* volatile q = std::malloc(16);
  g_counting = false;
  delete p;
  std::free(q);
  EXPECT_EQ(g_allocations, 2);
}

TEST(PluginCycleNoAlloc, EveryPluginInTheBuild) {
  const auto plugins = plugins_in_build();
  // The five of this tree at least: a plugin missing from the directory would pass silently.
  ASSERT_GE(plugins.size(), 5u);
  for (const auto& path : plugins) {
    for (double period : {0.002, 0.035}) {
      std::string failure;
      const long n = allocations_over_mission(path, period, false, failure);
      EXPECT_EQ(failure, "") << path << " at " << period << " s";
      EXPECT_EQ(n, 0) << path << " at " << period << " s";
    }
  }
}

TEST(PluginCycleNoAlloc, EveryPluginInTheBuildTriggeredByEstimates) {
  const auto plugins = plugins_in_build();
  ASSERT_GE(plugins.size(), 5u);
  for (const auto& path : plugins) {
    for (double period : {0.002, 0.035}) {
      std::string failure;
      const long n = allocations_over_mission(path, period, true, failure);
      EXPECT_EQ(failure, "") << path << " at " << period << " s, trigger: estimate";
      EXPECT_EQ(n, 0) << path << " at " << period << " s, trigger: estimate";
    }
  }
}

// The per-input failsafes on the cycle's thread: follow mode on a ground stream, the link lost
// (hover), back (follow), lost again until the landing, re-armed, mocap lost (hold) and back,
// lost until its landing, and a bad ground setpoint: not one allocation.
TEST(PluginCycleNoAlloc, InputFailsafeTransitions) {
  flight::model::VehicleModel vehicle;
  std::string err;
  auto plugin = load_plugin(FLIGHT_PLUGIN_BUILD_DIR "/pid_cascade.so", PluginPolicy{}, to_abi(vehicle), "", 0.002, err);
  ASSERT_NE(plugin, nullptr) << err;
  CoreConfig cfg;
  cfg.setpoint_land_after_s = 1.0;
  cfg.mocap_hold_s = 1.0;
  FlightCore core(vehicle, cfg);
  core.set_plugin(plugin.get());
  constexpr int64_t kP = 2'000'000;
  int64_t t = 1'000'000'000, mocap_ns = t;
  Estimate e;
  e.flags = kEstimateValid;
  bool ground_on = true, mocap_on = true;
  long allocations = 0;
  auto run = [&](double s, bool count = true) {
    for (int64_t end = t + static_cast<int64_t>(s * 1e9); t < end; t += kP) {
      e.stamp_ns = e.sample_stamp_ns = t;
      if (mocap_on) mocap_ns = t;
      e.mocap_sample_stamp_ns = mocap_ns;
      GroundSetpoint g;
      g.stamp_ns = t;
      g.position_m = {0.5 * static_cast<double>(t) * 1e-9, 0, 1};
      g.velocity_mps = {0.5, 0, 0};
      if (static_cast<uint64_t>(t / kP) % 97 == 0) g.position_m[1] = std::nan("");
      g_allocations = 0;
      g_counting = count;
      const CycleOutput o = core.cycle(t, &e, ground_on ? &g : nullptr);
      core.controller_switch().shadow_step();  // a candidate's shadow run counts too
      g_counting = false;
      allocations += g_allocations;
      e.position_m = o.reference.position_m;
      if (e.position_m[2] < 0) e.position_m[2] = 0;
    }
  };
  auto command = [&](CommandEvent::Kind k, std::array<double, 3> p = {}) {
    CommandEvent ev;
    ev.kind = k;
    ev.position_m = p;
    core.apply(ev, t);
  };
  e.position_m = {0, 0, 0};
  run(0.1, false);
  command(CommandEvent::arm);
  command(CommandEvent::setpoint, {0, 0, 1});
  run(1.0, false);
  command(CommandEvent::follow);
  ASSERT_EQ(core.mode(), Mode::follow) << core.last_event().text;
  run(1.0);
  ground_on = false;
  run(0.5);
  EXPECT_EQ(core.mode(), Mode::setpoint_hover);
  ground_on = true;
  run(0.5);
  EXPECT_EQ(core.mode(), Mode::follow);
  ground_on = false;
  run(6.0);
  EXPECT_FALSE(core.armed()) << core.last_event().text;
  ground_on = true;
  command(CommandEvent::arm);
  command(CommandEvent::setpoint, {0, 0, 1});
  run(1.0);
  mocap_on = false;
  run(0.5);
  EXPECT_EQ(core.mode(), Mode::mocap_hold);
  mocap_on = true;
  run(0.5);
  EXPECT_EQ(core.mode(), Mode::position);
  mocap_on = false;
  run(8.0);
  EXPECT_FALSE(core.armed()) << core.last_event().text;
  EXPECT_GT(core.counters().ground_rejected, 0u);
  EXPECT_EQ(allocations, 0);
}
