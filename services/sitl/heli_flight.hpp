#pragma once
// flight-sitl for the 2-DOF helicopter of seed 002 (a model file of kind heli2dof): flight-sim
// --plant heli2dof (with the step file's torque pulses), flight-mocap, flight-estimator and
// flightd with a motor-voltage plugin fly a pitch/yaw step file, in lockstep or real time; then
// the per-step figures (heli_metrics.hpp) are printed, written to --json and drawn (--plot).
#include <cstdint>
#include <string>

namespace flight::sitl {

struct HeliFlightOptions {
  std::string bin_dir;      // where flight-sim, flightd ... are
  std::string model, steps_path, config, controller, params, plugin_dir;
  std::string json_path, plot_path, run_dir;
  std::string trigger;        // real time: flightd --trigger (empty: its config's)
  int sensor_priority = 70;   // real time: --rt-priority of flight-sim, flight-mocap, flight-estimator
  bool lockstep = false, quiet = false;
  uint64_t seed = 1;
  int domain = 0;
  // The domain came from flight-sitl's lease, not from the caller: a stalled start may move the
  // flight to another one.
  bool own_domain = false;
  double rate = 500, mocap_noise = 0.001, mocap_latency = 0.005, timeout_s = 600;
};

// Returns flight-sitl's exit code: 0 when the step file was flown to its end, 1 when the flight
// failed, 2 for bad input, 3 when a process could not start, 4 for DDS.
int fly_heli(const HeliFlightOptions& o);

}  // namespace flight::sitl
