#pragma once
// flightd's configuration file (/etc/flight/flightd.yaml; deploy/config/flightd.yaml documents
// every key). Command-line flags override single keys, so that flight-sitl can reuse one file.
#include <cstdint>
#include <string>

#include "safety_envelope.hpp"
#include "setpoint_loss.hpp"

namespace flight::daemon {

enum class TimeMode { realtime, lockstep };
// What starts a real-time cycle: a fixed-rate timer, or the arrival of a state estimate
// (loop_trigger.hpp has the rule). Lockstep always runs one cycle per simulator step.
enum class LoopTrigger { timer, estimate };

struct DaemonConfig {
  std::string vehicle_model;           // path of the vehicle model file
  double loop_rate_hz = 500.0;
  TimeMode time_mode = TimeMode::realtime;
  LoopTrigger trigger = LoopTrigger::timer;
  int rt_priority = 80;                // SCHED_FIFO priority of the control thread
  // SCHED_FIFO priority of every other thread (Fast DDS's, which deliver the estimate to the
  // loop), below the control thread's; 0 (the default) leaves them SCHED_OTHER. Real time only.
  // Not the default: with flightd's DDS threads at SCHED_FIFO 70 every flightctl call took 1.5 s
  // instead of 0.48 (a swap 2.06 s instead of 0.65), on an idle machine.
  int dds_priority = 0;
  int rt_cpu = -1;                     // CPU to pin the control thread to, -1: none
  bool lock_memory = true;

  std::string plugin;                  // name (looked up in plugin_dir) or path of a plugin .so
  std::string plugin_dir;              // only plugins inside this directory are loaded
  std::string plugin_params_yaml;      // params handed to create(), as YAML text
  bool require_root_owned_plugins = false;  // deployment: refuse plugins not owned by root

  std::string mission;                 // optional mission file
  bool autostart = false;              // arm and start the mission at the first valid estimate

  double estimate_timeout_s = 0.1;     // older estimate: failsafe
  double failsafe_descent_s = 3.0;     // open-loop descent before the motors stop
  double mocap_timeout_s = 0.2;        // estimate's newest mocap sample older: hold on the IMU (0: off)
  double mocap_hold_s = 2.0;           // ... this long, then land
  double setpoint_timeout_s = 0.25;    // follow mode: newest ground setpoint older: setpoint_loss
  double setpoint_land_after_s = 5.0;  // hover this long without the ground link, then land
  SetpointLoss setpoint_loss = SetpointLoss::hover;
  bool follow_after_mission = false;   // follow the ground stream once the mission ends in the air
  double status_rate_hz = 10.0;
  int domain_id = 0;

  // Hot-swap (flightctl swap, a mission item's swap:); times in loop time.
  double swap_shadow_s = 0.5;          // candidate runs beside the active controller this long
  double swap_blend_s = 0.2;           // what handover leaves of the output difference fades this fast
  double swap_window_s = 3.0;          // after the switch: misbehaviour rolls back
  double swap_max_error_growth_m = 0.5;
  double swap_step_budget = 0.25;      // step() may take this share of the loop period
  double swap_vet_timeout_s = 5.0;     // wall time for the out-of-process vetting

  // A restart in flight (resume_state.hpp): the file kept while armed, for the flightd started
  // next ("": none kept or read, and a restarted flightd starts disarmed whatever the vehicle
  // does), and how old it may be for that flightd to trust it and take over.
  std::string resume_file;
  double resume_max_age_s = 10.0;

  SafetyEnvelope envelope;             // geofence, tilt, speed, output limits (safety_envelope.hpp)
  Watchdog watchdog;                   // the active controller's timing, real time only
};

// Reads the file. Returns an empty string on success, otherwise a message naming the key.
std::string load_config(const std::string& path, DaemonConfig& out);
// "timer" or "estimate"; false for anything else.
bool parse_trigger(const std::string& s, LoopTrigger& out);
const char* trigger_name(LoopTrigger t);
// "hover" or "hold_last"; false for anything else.
bool parse_setpoint_loss(const std::string& s, SetpointLoss& out);
// Checks values (rates, limits). Same return convention.
std::string validate(const DaemonConfig& c);

}  // namespace flight::daemon
