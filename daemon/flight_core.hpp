#pragma once
// What one control cycle decides, with no threads, clocks or DDS in it, so that tests can drive it
// directly: estimate checks, arming, the reference (setpoint or mission), the plugin call, mixing,
// landing detection and the failsafe. Called only from the RT thread; nothing here allocates.
#include <array>
#include <cstdint>
#include <string>

#include "flight/mission/attitude_steps.hpp"
#include "flight/mission/mission.hpp"
#include "flight/model/mixer.hpp"
#include "flight/model/vehicle_model.hpp"
#include "controller_switch.hpp"
#include "fallback_controller.hpp"
#include "safety_envelope.hpp"
#include "setpoint_loss.hpp"
#include "flight/plugin_api.h"

namespace flight::daemon {

class LoadedPlugin;

// StateEstimate.flags bit that says the estimate may be used (flight::msg::ESTIMATE_VALID).
inline constexpr uint32_t kEstimateValid = 1;

// A state estimate as the loop sees it (a plain copy of flight::msg::StateEstimate).
struct Estimate {
  int64_t stamp_ns = 0;
  int64_t sample_stamp_ns = 0;
  int64_t mocap_sample_stamp_ns = 0;  // newest mocap pose the estimate contains (0: none)
  int64_t received_ns = 0;            // CLOCK_MONOTONIC when flightd's listener got it
  int64_t posted_ns = 0;              // real time: when the listener handed it to the RT thread
  uint64_t step = 0;
  uint32_t flags = 0;
  std::array<double, 3> position_m{};
  std::array<double, 3> velocity_mps{};
  std::array<double, 4> attitude_q{1, 0, 0, 0};
  std::array<double, 3> angular_velocity_radps{};
};

// A ground-station reference as the loop sees it (a plain copy of flight::msg::GroundSetpoint).
struct GroundSetpoint {
  int64_t stamp_ns = 0;  // when the station produced it: freshness is judged by this
  uint32_t seq = 0;
  uint64_t step = 0;
  std::array<double, 3> position_m{};
  std::array<double, 3> velocity_mps{};
  double yaw_rad = 0.0;
};

// Requests from the service thread, already checked there (finite, in range, mission loaded).
struct CommandEvent {
  enum Kind : uint8_t { arm, disarm, setpoint, start_mission, land, reset_stats, follow } kind = arm;
  uint32_t id = 0;  // the requester's (ControlLoop::push_command), returned in its CommandResult
  std::array<double, 3> position_m{};
  double yaw_rad = 0.0;
  const mission::Mission* mission = nullptr;  // owned by the service thread, outlives the loop
  // start_mission on a 2-DOF helicopter: its pitch/yaw step file instead (same ownership).
  const mission::AttitudeSteps* attitude_steps = nullptr;
};

// Checks a position setpoint from outside (flightctl): finite, and inside the flying volume
// |x|, |y| <= 1000 m, 0 <= z <= 500 m. Empty string when acceptable, else why not.
std::string check_setpoint(const std::array<double, 3>& position_m, double yaw_rad);
// The same test without the message, for the RT thread (ground setpoints).
bool setpoint_acceptable(const std::array<double, 3>& position_m, double yaw_rad);

// failsafe: blind descent (no usable estimate). mocap_hold: the estimate runs on the IMU alone,
// position held for a bounded time. setpoint_hover / setpoint_extrapolate: follow mode's link is
// quiet (SetpointLoss). failsafe_land: a controlled landing after a hold or a hover ran out.
// fallback: the plugin is no longer trusted (an envelope breach, output no flight justifies, a
// step too slow): flightd's own controller holds, then lands.
enum class Mode : uint8_t {
  disarmed, armed_idle, position, mission, failsafe, follow, mocap_hold, setpoint_hover, setpoint_extrapolate, failsafe_land,
  fallback
};
const char* mode_name(Mode m);
// Modes an operator's setpoint, land or mission request may not override (disarm always works).
bool is_failsafe(Mode m);

struct CycleOutput {
  bool armed = false;
  int count = 0;
  std::array<double, model::kMaxRotors> rotor_speed_radps{};
  mission::Reference reference;
  bool used_estimate = false;  // a valid estimate was used this cycle
};

// Counters the RT thread keeps and the status publisher reads from a snapshot.
struct CoreCounters {
  uint64_t cycles = 0;
  uint64_t estimate_rejected = 0;
  uint64_t plugin_errors = 0;
  uint64_t saturated = 0;
  uint64_t ground_rejected = 0;  // ground setpoints refused: non-finite, outside the volume, from the future
  uint64_t fallbacks = 0;        // times the fallback controller took over
  uint64_t plugin_crashes = 0;   // a plugin call crashed or called exit(): plugins are not called again
};

// A short description of the newest event, fixed-size so that the RT thread can write it.
struct EventText {
  char text[96] = {};
  uint64_t seq = 0;
};

// What one request came to, for whoever asked: typed, so that nobody has to read the event text
// to learn whether it worked. done: carried out; already: nothing to do (arm while armed);
// refused: not now, or not at all (text says why); crashed: a plugin crashed in carrying it out.
enum class CommandCode : uint8_t { done, already, refused, crashed };
const char* command_code_name(CommandCode c);
struct CommandResult {
  uint32_t id = 0;  // CommandEvent::id
  bool ok = false;
  CommandCode code = CommandCode::refused;
  EventText text;   // the event it produced; empty if none (a setpoint taken, a disarm while disarmed)
};

struct CoreConfig {
  double estimate_timeout_s = 0.1;
  double failsafe_descent_s = 3.0;
  double landing_descent_mps = 0.4;
  double period_s = 0.002;
  // Per-input freshness. mocap: the estimate's newest mocap sample older than this while the
  // estimate itself is still valid (IMU propagation) -> hold for mocap_hold_s, then land. 0: off.
  double mocap_timeout_s = 0.2;
  double mocap_hold_s = 2.0;
  // Follow mode: the newest ground setpoint older than this -> setpoint_loss.
  double setpoint_timeout_s = 0.25;
  double setpoint_land_after_s = 5.0;  // hover this long without the link, then land
  SetpointLoss setpoint_loss = SetpointLoss::hover;
  bool follow_after_mission = false;   // a mission that ends without landing hands over to follow
  SafetyEnvelope envelope;
  Watchdog watchdog;
  bool watchdog_on = false;            // real time only (config.hpp)
};

class FlightCore {
 public:
  FlightCore(const model::VehicleModel& vehicle, const CoreConfig& cfg);

  // The controller the daemon starts with. Later ones come through the switch (offer(), or a
  // mission item's `swap:` with an instance prepared beforehand). The manager owns instances.
  void set_plugin(const LoadedPlugin* plugin);
  [[nodiscard]] ControllerSwitch& controller_switch() { return switch_; }
  [[nodiscard]] const LoadedPlugin* plugin() const { return switch_.active(); }
  // [rt] The instance to swap to when the mission reaches item `index` (its `swap:`); the
  // switch takes ownership of handing it back. False when the slot is taken or out of range.
  bool prepare_mission_swap(size_t index, const LoadedPlugin* p, const SwapPolicy& policy);
  void apply(const CommandEvent& ev, int64_t now_ns);
  // Arms and starts this mission at the first cycle with a valid estimate (deterministic in lockstep).
  void set_autostart(const mission::Mission* m) { autostart_ = m; }
  // The same for a 2-DOF helicopter's pitch/yaw step file.
  void set_autostart(const mission::AttitudeSteps* s) { autostart_steps_ = s; }
  // A flightd started after the previous one died with the vehicle armed (resume_state.hpp):
  // where that one armed. At the first valid estimate a vehicle still in the air (above the
  // arming point's ground band, or falling) is taken over by the fallback controller, which
  // holds and lands it against that point; one on the ground stays disarmed. Either way the
  // autostart is dropped: after a crash nothing takes off by itself. Multirotors only.
  void set_resume(const std::array<double, 3>& origin_m) {
    resume_origin_ = origin_m;
    resume_pending_ = true;
  }
  // Where the vehicle was armed (its ground reference); meaningful while armed.
  [[nodiscard]] const std::array<double, 3>& origin() const { return origin_; }
  // No arming (by request or autostart) before this loop time: a new flightd first listens for
  // another one that already flies the vehicle (flightd_main.cpp).
  void set_arm_not_before(int64_t ns) { arm_not_before_ns_ = ns; }
  [[nodiscard]] bool is_heli() const { return heli_; }
  // The watchdog's clock for timing step() (CLOCK_MONOTONIC ns); none: steps are not timed.
  void set_step_clock(int64_t (*clock)()) { step_clock_ = clock; }
  // [rt] Deadlines the loop missed in a row up to this cycle (real time; the watchdog reads it).
  void set_overruns_in_a_row(int n) { overruns_in_a_row_ = n; }
  // One cycle at time now_ns. fresh is the newest estimate if one arrived since the last cycle,
  // ground the newest ground-station setpoint likewise.
  CycleOutput cycle(int64_t now_ns, const Estimate* fresh, const GroundSetpoint* ground = nullptr);

  [[nodiscard]] Mode mode() const { return mode_; }
  [[nodiscard]] bool armed() const { return mode_ != Mode::disarmed; }
  [[nodiscard]] bool mission_complete() const { return mission_complete_; }
  [[nodiscard]] const CoreCounters& counters() const { return counters_; }
  [[nodiscard]] const EventText& last_event() const { return event_; }
  // What the last apply() came to.
  [[nodiscard]] const CommandResult& last_result() const { return result_; }
  // The newest kRecentEvents events by seq, for a reader that must see every one of them.
  static constexpr uint64_t kRecentEvents = 8;
  [[nodiscard]] const EventText& recent_event(uint64_t seq) const { return recent_[seq % kRecentEvents]; }
  [[nodiscard]] bool estimate_ok(int64_t now_ns) const;
  [[nodiscard]] const Estimate& estimate() const { return est_; }
  [[nodiscard]] bool ground_ok(int64_t now_ns) const;
  // The controller's input and applied output of the last cycle that stepped one (for vetting a
  // candidate on recent real inputs); stepped() says whether this cycle did.
  [[nodiscard]] const flight_plugin_input& last_input() const { return last_input_; }
  [[nodiscard]] const flight_plugin_output& last_output() const { return last_output_; }
  [[nodiscard]] bool stepped() const { return stepped_; }
  // [rt] A plugin call outside the cycle (the loop's shadow step) crashed or called exit():
  // plugins are not called again, and the vehicle lands on the fallback (see plugin_guard.hpp).
  void plugin_crashed(int64_t now_ns, const char* where, int cause);
  [[nodiscard]] bool plugins_dead() const { return counters_.plugin_crashes > 0; }

 private:
  static bool plausible(const Estimate& e);
  void event(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  void apply_command(const CommandEvent& ev, int64_t now_ns);
  // The request being applied is refused (its event says why).
  void refuse(CommandCode code = CommandCode::refused) {
    result_.ok = false;
    result_.code = code;
  }
  void enter_failsafe(int64_t now_ns, const char* why);
  // Both vehicles' reasons not to arm now (each with its event): true when refused.
  bool arming_refused(int64_t now_ns);
  // The loop period's dt from two stamps, bounded to [0.2, 5] periods.
  [[nodiscard]] double clamped_dt(int64_t now_ns, int64_t last_ns) const;
  // The fallback controller takes over from the plugin; why is the event text.
  void enter_fallback(int64_t now_ns, const char* why);
  // A flight's state from nothing, with this ground reference (arming, or a resume).
  void start_flight(const std::array<double, 3>& origin_m);
  // set_resume()'s decision, at the first cycle with a valid estimate.
  void resume(int64_t now_ns);
  // Envelope and watchdog on this cycle's estimate and timing: true when the fallback took over.
  bool supervise_envelope(int64_t now_ns);
  // The plugin's output judged against what the rotors can give, and the rotor speeds it mixed
  // to: true when the fallback took over.
  bool judge_output(int64_t now_ns, const flight_plugin_output& out, const CycleOutput& o);
  void fallback_output(int64_t now_ns, const mission::Reference& ref, CycleOutput& o);
  [[nodiscard]] double control_yaw() const;  // the estimate's heading
  void take_ground(int64_t now_ns, const GroundSetpoint& g);
  [[nodiscard]] bool mocap_stale(int64_t now_ns) const;
  void supervise_mocap(int64_t now_ns);
  void supervise_setpoint_link(int64_t now_ns);
  void start_failsafe_landing(int64_t now_ns);
  bool enter_follow(int64_t now_ns);
  void disarm(const char* why);
  flight_plugin_input make_input(int64_t now_ns, const mission::Reference& ref, bool on_ground) const;
  void to_rotors(const flight_plugin_output& out, int32_t kind, CycleOutput& o) const;
  void idle(CycleOutput& o) const;
  mission::Reference reference(int64_t now_ns) const;
  // The 2-DOF helicopter (heli_core.cpp): no mixer, voltages passed through within the model's
  // limits, no ground or landing; a lost input ramps the voltages to 0 V, then disarms.
  CycleOutput heli_cycle(int64_t now_ns, bool est_ok, CycleOutput& o);
  bool heli_command(const CommandEvent& ev, int64_t now_ns);
  mission::Reference heli_reference(int64_t now_ns) const;
  void heli_ramp_down(int64_t now_ns, Mode mode, const char* why);
  void to_volts(const flight_plugin_output& out, CycleOutput& o) const;
  [[nodiscard]] double heli_yaw() const;

  model::VehicleModel vehicle_;
  model::Mixer mixer_;
  CoreConfig cfg_;
  ControllerSwitch switch_;
  static constexpr size_t kMaxMissionSwaps = 64;
  struct Prepared {
    const LoadedPlugin* plugin = nullptr;
    SwapPolicy policy;
  };
  std::array<Prepared, kMaxMissionSwaps> prepared_{};
  int last_phase_ = -1;
  int pending_swap_item_ = -1;   // a mission swap waiting for its item's swap_after_s
  int64_t pending_swap_ns_ = 0;
  uint32_t mission_swap_id_ = 1u << 31;  // ids of mission swaps, apart from the manager's
  std::array<double, model::kMaxRotors> prev_rotor_radps_{};
  int32_t output_kind_ = FLIGHT_OUTPUT_THRUST_TORQUE;
  bool heli_ = false;
  const mission::AttitudeSteps* steps_ = nullptr;          // the helicopter's step file in flight
  const mission::AttitudeSteps* autostart_steps_ = nullptr;
  double hold_pitch_ = 0.0;
  std::array<double, 2> ramp_from_v_{};                     // voltages when the ramp down began

  Mode mode_ = Mode::disarmed;
  Estimate est_;
  bool have_estimate_ = false;
  int64_t last_good_ns_ = 0;
  int64_t last_step_ns_ = 0;

  std::array<double, 3> origin_{};         // where the vehicle was armed: the ground reference
  std::array<double, 3> resume_origin_{};  // set_resume(): the previous flightd's arming point
  bool resume_pending_ = false;
  std::array<double, 3> hold_{};           // position setpoint
  double hold_yaw_ = 0.0;
  const mission::Mission* mission_ = nullptr;
  const mission::Mission* autostart_ = nullptr;
  int64_t mission_start_ns_ = 0;
  bool mission_complete_ = false;
  int64_t landing_start_ns_ = 0;           // landing commanded (land request or failsafe)
  bool landing_ = false;
  int64_t touchdown_since_ns_ = -1;
  int64_t failsafe_start_ns_ = 0;
  GroundSetpoint ground_;
  bool have_ground_ = false;
  bool mocap_seen_ = false;                // a mocap-lost failsafe needs mocap to have been there
  Mode resume_mode_ = Mode::position;      // what a mocap hold returns to
  std::array<double, 3> resume_hold_{};
  double resume_yaw_ = 0.0;
  int64_t mocap_lost_ns_ = 0;
  int64_t setpoint_lost_ns_ = 0;
  int consecutive_plugin_errors_ = 0;
  FallbackController fallback_;
  std::array<double, 4> reach_{};          // thrust and torques the rotors can give
  int64_t fallback_start_ns_ = 0;
  int64_t last_fallback_step_ns_ = 0;
  int unreachable_cycles_ = 0;
  int64_t spread_since_ns_ = -1;
  int slow_steps_ = 0;
  int overruns_in_a_row_ = 0;
  int64_t (*step_clock_)() = nullptr;
  int64_t arm_not_before_ns_ = 0;
  flight_plugin_output last_output_{};
  flight_plugin_input last_input_{};
  bool stepped_ = false;

  CoreCounters counters_;
  EventText event_;
  std::array<EventText, kRecentEvents> recent_{};
  CommandResult result_;
  bool in_apply_ = false;
};

}  // namespace flight::daemon
