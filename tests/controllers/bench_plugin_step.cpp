// step() time of every controller plugin in the build, through the C ABI as flightd calls it.
// Not a test: run build/bin/bench_plugin_step; the median of the repetitions is the figure
// (target: under 2 us on the two-core VM).
#include <benchmark/benchmark.h>
#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "flight/plugin_api.h"

namespace {

flight_vehicle vehicle() {
  flight_vehicle v{};
  v.struct_size = sizeof(v);
  v.rotor_count = 4;
  v.mass_kg = 0.996;
  v.gravity_mps2 = 9.81;
  v.arm_length_m = 0.225;
  v.inertia_kgm2[0] = v.inertia_kgm2[1] = 0.01073;
  v.inertia_kgm2[2] = 0.02135;
  v.k_thrust = 1.32922e-5;
  v.k_drag = 9.39741e-7;
  v.motor_time_constant_s = 0.02;
  v.rotor_speed_min_radps = 100;
  v.rotor_speed_max_radps = 900;
  return v;
}

void bench_step(benchmark::State& state, const std::string& path) {
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  const auto* e = h ? static_cast<const flight_plugin_entry_t*>(dlsym(h, FLIGHT_PLUGIN_ENTRY_SYMBOL)) : nullptr;
  if (!e) {
    state.SkipWithError("cannot load the plugin");
    return;
  }
  const flight_vehicle v = vehicle();
  char err[256] = "";
  flight_plugin_instance* inst = e->create(&v, "", 0.002, err, sizeof err);
  if (!inst) {
    state.SkipWithError(err);
    return;
  }
  flight_plugin_input in{};
  in.struct_size = sizeof(in);
  in.flags = FLIGHT_INPUT_ARMED;
  in.dt_s = 0.002;
  in.attitude_q[0] = 1.0;
  in.ref_position_m[0] = 1.0;
  in.ref_position_m[2] = 1.0;
  flight_plugin_output out{};
  out.struct_size = sizeof(out);
  uint64_t k = 0;
  for (auto _ : state) {
    // A moving state, so that nothing is constant-folded and the branches vary as in flight.
    const double t = static_cast<double>(k++ & 1023) * 1e-3;
    in.position_m[0] = 0.1 * t;
    in.position_m[2] = 1.0 - 0.01 * t;
    in.velocity_mps[0] = 0.05 * t;
    in.angular_velocity_radps[1] = 0.01 * t;
    in.stamp_ns = static_cast<int64_t>(k) * 2'000'000;
    benchmark::DoNotOptimize(e->step(inst, &in, &out));
    benchmark::ClobberMemory();
  }
  e->destroy(inst);
  dlclose(h);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> plugins;
  for (const auto& f : std::filesystem::directory_iterator(FLIGHT_PLUGIN_BUILD_DIR))
    if (f.path().extension() == ".so") plugins.push_back(f.path().string());
  std::sort(plugins.begin(), plugins.end());
  for (const auto& p : plugins)
    benchmark::RegisterBenchmark(("step/" + std::filesystem::path(p).stem().string()).c_str(), bench_step, p)
        ->Repetitions(9)
        ->ReportAggregatesOnly(true);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
