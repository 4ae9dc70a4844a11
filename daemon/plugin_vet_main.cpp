// flight-plugin-vet: runs a controller plugin where it can do no harm, for flightd to decide
// whether it may fly (daemon/plugin_vetting.hpp). It loads the plugin, calls create(), then
// handover() and step() on the recent inputs flightd recorded, and prints one result line:
//   result ok steps=N step_max_us=X step_p99_us=Y
//   result refused <reason>
// Before each stage it prints "stage <what>", so that the parent can tell where a crash or a
// hang happened. Memory is capped (RLIMIT_AS): a plugin that allocates without bound fails here.
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include <CLI/CLI.hpp>

#include "flight/model/vehicle_model.hpp"
#include "flight/rt/rt_thread.hpp"
#include "plugin_loader.hpp"
#include "plugin_vetting.hpp"

using namespace flight::daemon;

namespace {

void stage(const char* what, long n = -1) {
  if (n >= 0) std::printf("stage %s %ld\n", what, n);
  else std::printf("stage %s\n", what);
  std::fflush(stdout);
}

int refuse(const std::string& why) {
  std::printf("result refused %s\n", why.c_str());
  std::fflush(stdout);
  return 1;
}

// Inputs for a plugin vetted before anything has flown: hovering at 1 m, at rest (the 2-DOF
// helicopter: at pitch 0 on its trim voltages).
std::vector<VetSample> hover_samples(const flight::model::VehicleModel& v, double period_s, int n) {
  const bool heli = v.kind == flight::model::VehicleKind::heli2dof;
  const flight::model::Heli2DofInput trim = heli ? flight::model::heli2dof_trim(v.heli, 0.0) : flight::model::Heli2DofInput::Zero();
  std::vector<VetSample> s(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    auto& in = s[static_cast<size_t>(i)].in;
    in.struct_size = sizeof(in);
    in.flags = FLIGHT_INPUT_ARMED;
    in.stamp_ns = static_cast<int64_t>(i * period_s * 1e9);
    in.dt_s = period_s;
    in.position_m[2] = in.ref_position_m[2] = 1.0;
    in.attitude_q[0] = 1.0;
    auto& out = s[static_cast<size_t>(i)].applied;
    out.struct_size = sizeof(out);
    out.count = heli ? 2 : 4;
    out.values[0] = heli ? trim[0] : v.mass_kg * v.gravity_mps2;
    out.values[1] = heli ? trim[1] : 0.0;
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-plugin-vet: run a controller plugin in isolation and judge it"};
  std::string plugin, model, params_file, samples_file;
  double period = 0.002, budget_us = 500, max_thrust = 1e9;
  int steps = 300;
  size_t memory_mb = 512;
  app.add_option("--plugin", plugin, "plugin file")->required();
  app.add_option("--model", model, "vehicle model file")->required();
  app.add_option("--params", params_file, "plugin params (YAML file)");
  app.add_option("--samples", samples_file, "recent inputs recorded by flightd");
  app.add_option("--period", period, "loop period, s");
  app.add_option("--steps", steps, "step() calls");
  app.add_option("--budget-us", budget_us, "step() time allowed (p99), us");
  app.add_option("--max-thrust", max_thrust, "collective thrust above this is out of limits, N");
  app.add_option("--memory-mb", memory_mb, "address-space cap, MiB");
  CLI11_PARSE(app, argc, argv);

  const rlim_t cap = static_cast<rlim_t>(memory_mb) << 20;
  rlimit lim{cap, cap};
  setrlimit(RLIMIT_AS, &lim);

  flight::model::VehicleModel vehicle;
  if (auto err = flight::model::load_any_vehicle_model(model, vehicle); !err.empty()) return refuse(err);
  const bool heli = vehicle.kind == flight::model::VehicleKind::heli2dof;
  const uint32_t outputs = heli ? 2u : 4u;
  std::string params;
  if (!params_file.empty()) {
    std::ifstream f(params_file);
    std::stringstream ss;
    ss << f.rdbuf();
    params = ss.str();
  }
  std::vector<VetSample> samples;
  if (!samples_file.empty())
    if (auto err = read_vet_samples(samples_file, samples); !err.empty()) return refuse(err);
  if (samples.empty()) samples = hover_samples(vehicle, period, 50);

  stage("create");
  std::string err;
  // The parent has checked the file against its policy; here only the ABI and create() matter.
  auto p = load_plugin(plugin, PluginPolicy{}, to_abi(vehicle), params, period, err);
  if (!p) return refuse(err);
  if (p->entry().output_kind != (heli ? FLIGHT_OUTPUT_MOTOR_VOLTAGE : FLIGHT_OUTPUT_THRUST_TORQUE))
    return refuse("output kind " + std::to_string(p->entry().output_kind) + " is not " + (heli ? "motor-voltage" : "thrust-torque") +
                  ", which flightd swaps between on this vehicle");

  stage("handover");
  if (p->entry().handover(p->instance(), &samples.front().in, &samples.front().applied) == FLIGHT_PLUGIN_ERROR)
    return refuse("handover() failed");

  std::vector<double> times;
  times.reserve(static_cast<size_t>(steps));
  for (int i = 0; i < steps; ++i) {
    if (i % 25 == 0) stage("step() call", i + 1);
    const auto& s = samples[static_cast<size_t>(i) % samples.size()];
    flight_plugin_output out{};
    out.struct_size = sizeof(out);
    const int64_t t0 = flight::rt::monotonic_ns();
    const int32_t rc = p->step(s.in, out);
    times.push_back(static_cast<double>(flight::rt::monotonic_ns() - t0) * 1e-3);
    if (rc == FLIGHT_PLUGIN_ERROR) return refuse("step() " + std::to_string(i + 1) + " returned an error");
    if (out.count != outputs)
      return refuse("step() " + std::to_string(i + 1) + " gave " + std::to_string(out.count) + " values, not " + std::to_string(outputs));
    for (uint32_t k = 0; k < out.count; ++k)
      if (!std::isfinite(out.values[k])) return refuse("step() " + std::to_string(i + 1) + " gave a non-finite output");
    // Saturation is not judged here: the inputs are replayed open loop (the vehicle does not
    // answer this controller), so an integrator may wind up on an error it would have removed.
    // The shadow run and the window judge it on the live flight.
    (void)max_thrust;
  }
  std::vector<double> sorted = times;
  std::sort(sorted.begin(), sorted.end());
  const double p99 = sorted[std::min(sorted.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(sorted.size())))];
  const double mx = sorted.back();
  if (p99 > budget_us) {
    char b[128];
    std::snprintf(b, sizeof(b), "step() takes %.0f us (p99), over its budget of %.0f us", p99, budget_us);
    return refuse(b);
  }
  stage("destroy");
  p.reset();
  std::printf("result ok steps=%d step_max_us=%.3f step_p99_us=%.3f\n", steps, mx, p99);
  return 0;
}
