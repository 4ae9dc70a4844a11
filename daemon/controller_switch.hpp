#pragma once
// The RT side of a controller hot-swap: which plugin instance drives the vehicle, and how a new
// one takes over without a bump and hands back if it misbehaves.
//
//   offer(candidate)  ->  shadow   : candidate steps beside the active one on the same inputs,
//                                    after the cycle's output has gone out;
//                                    its outputs are checked, never applied
//                     ->  switch   : at a cycle boundary, handover(input, output in force), then
//                                    the difference left between the new law's output and the
//                                    one in force is blended away over blend_cycles
//                     ->  window   : the new controller is watched; misbehaviour rolls back to
//                                    the previous one (kept warm), the same bumpless way
//                     ->  settled  : the previous instance stays warm until the next switch
//
// Everything here runs on the RT thread, in the cycle, with no allocation and no lock. Instances
// are owned by the manager thread: the switch only hands back pointers it no longer uses
// (pop_released) so that the manager can destroy them and unload their libraries.
// ros2_control switches controllers with no transfer of state (the robot jerks); here the
// framework guarantees the first output, whatever the plugin's own handover manages.
#include <array>
#include <cstdint>

#include "flight/plugin_api.h"

namespace flight::daemon {

class LoadedPlugin;

struct SwapPolicy {
  int shadow_cycles = 250;          // candidate runs beside the active controller this long
  int blend_cycles = 100;           // remaining output difference fades out over this many cycles
  int window_cycles = 1500;         // after the switch: rollback on misbehaviour
  // Consecutive unusable or over-budget cycles tolerated: fewer than the core's failsafe count
  // (5), so that a bad new controller is rolled back before the vehicle goes into failsafe.
  int max_bad_cycles = 3;
  int max_saturated_cycles = 50;    // consecutive saturated / out-of-limit outputs tolerated
  // Tracking error may grow this much over its level at the switch. Only a growing error counts
  // (higher at each of the last three samples, error_sample_cycles apart): a step of the
  // reference right after a switch raises the error too, but then it falls.
  double max_error_growth_m = 0.5;
  int error_sample_cycles = 100;
  double step_budget_s = 0.0005;    // step() wall time allowed (a share of the loop period)
  double max_thrust_n = 1e9;        // outputs above this (or below 0) are out of limits
  // The 2-DOF helicopter (FLIGHT_OUTPUT_MOTOR_VOLTAGE): two outputs, each out of limits beyond
  // +-max_voltage_v; the tracking error is then the attitude error (pitch, yaw) in rad, and
  // max_error_growth_m is read in rad.
  bool motor_voltage = false;
  std::array<double, 2> max_voltage_v{1e9, 1e9};
  [[nodiscard]] uint32_t output_count() const { return motor_voltage ? 2u : 4u; }
};

enum class SwapResult : uint8_t { switched, refused, rolled_back };
const char* swap_result_name(SwapResult r);

// One swap's outcome. `final` is false for the report at the switch itself and true once the
// window has passed (or the swap was refused or rolled back).
struct SwapReport {
  uint32_t id = 0;                  // the manager's number for this swap
  uint64_t seq = 0;                 // reports so far (status readers see every one by seq)
  bool final = false;
  SwapResult result = SwapResult::switched;
  char from[32] = {}, to[32] = {};
  char reason[96] = {};
  int64_t switch_ns = 0;            // time of the switch cycle (0: never switched)
  double output_step = 0.0;         // largest rotor thrust change at the switch / per-rotor hover thrust
  double deviation_m = 0.0;         // tracking error in the window above its level before the switch
  uint64_t missed_cycles = 0;       // loop deadlines missed from offer to the end of the window
  double shadow_step_max_us = 0.0;  // candidate's slowest step() while shadowing
};

class ControllerSwitch {
 public:
  explicit ControllerSwitch(const SwapPolicy& defaults = {}) : defaults_(defaults) {}

  // Not a swap: the controller the daemon starts with, or none.
  void set_initial(const LoadedPlugin* p) { active_ = p; }
  [[nodiscard]] const LoadedPlugin* active() const { return active_; }
  [[nodiscard]] const LoadedPlugin* previous() const { return previous_; }
  [[nodiscard]] const LoadedPlugin* candidate() const { return candidate_; }
  [[nodiscard]] bool busy() const { return phase_ != Phase::idle; }

  // [rt] Starts a swap to c. False (and c released) when one is already in progress.
  bool offer(const LoadedPlugin* c, const SwapPolicy& policy, uint32_t id);

  // [rt] One cycle in flight: steps the active controller on `in`; `out` is what is to be
  // applied. `applied` is the output in force (the last cycle's). In a shadow run it keeps `in`
  // and `applied` for shadow_step(), and switches once the candidate has passed enough of them.
  int32_t step(const flight_plugin_input& in, const flight_plugin_output& applied, flight_plugin_output& out,
               int64_t now_ns);
  // [rt] After the cycle's output has gone to the publisher: the candidate in a shadow run
  // steps on the cycle's input, off the path to the actuators, so that checking it costs the
  // cycle's slack, never its output's latency. Does nothing outside a shadow run.
  void shadow_step();
  // [rt] A cycle in which no controller is stepped (disarmed, on the ground, failsafe): a pending
  // candidate takes over at once, there being no output to keep continuous; once it flies, the
  // controller before it flies the shadow run and the new one is watched in its window, as for
  // a swap in flight.
  void idle(int64_t now_ns);
  // [rt] The loop's count of missed deadlines, for the reports.
  void set_missed_total(uint64_t missed) { missed_total_ = missed; }
  // [rt] The switch cycle's rotor thrust change, measured by the core after mixing.
  void set_output_step(double fraction);
  [[nodiscard]] bool switched_this_cycle() const { return switched_now_; }

  // [rt] Drained by the loop after every cycle.
  bool pop_released(const LoadedPlugin*& p);
  bool pop_report(SwapReport& r);

 private:
  enum class Phase : uint8_t { idle, shadow, window };
  struct Watch {
    int bad_output = 0, saturated = 0, over_budget = 0;
    double step_max_ns = 0.0;
  };

  // The candidate starts its shadow run: the phase, its counters and its watch from nothing.
  void begin_shadow(const LoadedPlugin* c);
  int32_t timed_step(const LoadedPlugin* p, const flight_plugin_input& in, flight_plugin_output& out, double& ns);
  bool usable(int32_t rc, const flight_plugin_output& out, uint32_t expected_count) const;
  // Returns the reason to give up on the candidate/new controller, or nullptr.
  const char* watch(Watch& w, int32_t rc, const flight_plugin_output& out, double ns);
  void take_over(const LoadedPlugin* next, const flight_plugin_input& in, const flight_plugin_output& applied,
                 flight_plugin_output& out, int64_t now_ns);
  void release(const LoadedPlugin* p);
  void report(SwapResult r, bool final, const char* reason);

  SwapPolicy defaults_, policy_;
  Phase phase_ = Phase::idle;
  const LoadedPlugin* active_ = nullptr;
  const LoadedPlugin* previous_ = nullptr;
  const LoadedPlugin* candidate_ = nullptr;
  uint32_t swap_id_ = 0;
  int cycles_in_phase_ = 0;
  bool shadow_started_ = false;
  bool shadow_due_ = false;  // step() kept an input that shadow_step() has not run yet
  bool watch_on_flight_ = false;  // swapped on the ground: shadow run and window when it flies
  flight_plugin_input shadow_in_{};
  flight_plugin_output shadow_applied_{};
  bool switched_now_ = false;
  Watch watch_;
  std::array<double, 4> blend_offset_{};
  int blend_left_ = 0;
  double err_before_max_ = 0.0, err_at_switch_ = 0.0, err_window_max_ = 0.0;
  std::array<double, 3> err_samples_{};  // newest last
  uint64_t missed_total_ = 0, missed_at_offer_ = 0;
  SwapReport current_;
  uint64_t report_seq_ = 0;

  // Small fixed rings drained every cycle; a swap produces at most three entries of each.
  std::array<const LoadedPlugin*, 8> released_{};
  unsigned released_head_ = 0, released_tail_ = 0;
  std::array<SwapReport, 8> reports_{};
  unsigned reports_head_ = 0, reports_tail_ = 0;
};

}  // namespace flight::daemon
