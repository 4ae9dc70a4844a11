// Nothing in a control cycle allocates: FlightCore::cycle with the pid_cascade plugin (mission
// reference, plugin step, mixing, failsafe checks) runs after warm-up with malloc and operator new
// counted on this thread. malloc is interposed too, so a plugin written in C is covered as well.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "flight/mission/mission.hpp"
#include "flight/rt/histogram.hpp"
#include "flight/rt/spsc_queue.hpp"
#include "flight_core.hpp"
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

TEST(CycleNoAlloc, CounterSeesAnAllocation) {
  // The counter itself must work, or the next test proves nothing.
  g_allocations = 0;
  g_counting = true;
  int* volatile p = new int(3);  // volatile: the compiler may not elide the pair
  void* volatile q = std::malloc(16);
  g_counting = false;
  delete p;
  std::free(q);
  EXPECT_EQ(g_allocations, 2);
}

TEST(CycleNoAlloc, MissionFlightCyclesDoNotAllocate) {
  flight::model::VehicleModel vehicle;
  std::string err;
  auto plugin = load_plugin(FLIGHT_PLUGIN_BUILD_DIR "/pid_cascade.so", PluginPolicy{}, to_abi(vehicle), "", 0.002, err);
  ASSERT_TRUE(plugin) << err;
  flight::mission::Mission mission;
  ASSERT_EQ(flight::mission::Mission::load(FLIGHT_SOURCE_DIR "/deploy/missions/default.yaml", mission), "");
  FlightCore core(vehicle, CoreConfig{});
  core.set_plugin(plugin.get());
  core.set_autostart(&mission);
  flight::rt::LatencyHistogram hist;
  flight::rt::SpscQueue<CycleOutput, 64> out;

  Estimate e;
  e.flags = kEstimateValid;
  const int64_t period = 2'000'000;
  long allocations_in_cycles = 0;
  // 60 s of mission at 500 Hz: takeoff, hover, step, square, land, on a vehicle that follows the
  // reference closely (the estimate is set to the reference), so every branch of a flight runs.
  for (int k = 0; k < 30000; ++k) {
    e.stamp_ns = k * period;
    e.step = static_cast<uint64_t>(k);
    const bool warm = k >= 10;
    g_allocations = 0;
    g_counting = warm;
    const CycleOutput o = core.cycle(e.stamp_ns, &e);
    hist.record(1000 + k % 50);
    CycleOutput drained;
    out.try_push(o);
    out.try_pop(drained);
    g_counting = false;
    allocations_in_cycles += g_allocations;
    e.position_m = o.reference.position_m;
  }
  EXPECT_EQ(allocations_in_cycles, 0);
  EXPECT_TRUE(core.mission_complete()) << core.last_event().text;
  EXPECT_GT(core.counters().cycles, 29999u);
}
