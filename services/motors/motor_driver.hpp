// The logic of flight-motors, apart from its threads and sockets: ActuatorCommand in, DroneCAN
// RawCommand out, ESC Status and NodeStatus in, MotorFeedback out, and the safety rules that
// decide what the motors get when the input is bad or absent. Time comes in as arguments, so
// a test can run the driver against simulated ESCs on an in-memory bus at any speed.
//
// Safety rules, after PX4's and ArduPilot's ESC outputs:
//  - disarmed: every ESC gets 0 (stop), once per command as when armed;
//  - no fresh command within command_timeout_s: every ESC gets 0 at the tick rate, and the
//    fault is reported until commands come back (a stalled flightd must not leave the motors at
//    their last speed);
//  - a non-finite speed gives that ESC 0 (the disarmed value); a speed out of 0..max is clamped;
//    both are counted;
//  - an ESC whose Status stops for status_timeout_s, or whose node stops sending NodeStatus for
//    3 s (the DroneCAN offline timeout), is reported silent.
//
// Lockstep (the simulator owns time, flight-sitl --can --lockstep): every time argument is
// simulated time, and the driver sends exactly one RawCommand per simulator step and nothing
// else on that type, so that the simulated ESCs can tell from the count of transfers which step
// a RawCommand answers (the (k+1)-th answers step k). That rules out the timeout's zero stream:
// it would be measured on a clock that stands still between steps, and each of its transfers
// would be taken for the next step's answer. The command timeout is then judged in simulated
// time, between the stamps of consecutive commands (a gap is counted and reported as the same
// fault); what keeps the motors from running on an old command is the simulator itself: its
// time does not advance without the RawCommand of each step, and a step that stays unanswered
// stops the flight with a message naming what is missing (flight-sim --step-timeout).
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "flight/can/esc_calibration.hpp"
#include "flight/can/bus.hpp"
#include "flight/can/transfer.hpp"

namespace flight::motors {

inline constexpr int kMaxMotors = 8;

struct MotorDriverConfig {
  uint8_t node_id = 100;           // this node on the bus
  uint8_t priority = 8;            // RawCommand priority (0 highest); NodeStatus goes at 24
  int esc_count = 4;
  double command_timeout_s = 0.1;
  double status_timeout_s = 0.5;
  double node_offline_s = 3.0;
  double startup_grace_s = 3.0;    // ESCs boot slower than we do: silence is not a fault before this
  double zero_period_s = 0.02;     // while timed out, zero commands at 50 Hz: enough to hold every
                                   // ESC stopped, without filling the bus
  bool lockstep = false;           // see above: one RawCommand per step, times are simulated
  can::EscCalibration calibration = can::EscCalibration::linear(900.0);
};

struct MotorCommand {
  bool armed = false;
  int count = 0;
  std::array<double, kMaxMotors> rotor_speed_radps{};
};

enum Fault : uint32_t {
  kFaultCommandTimeout = 1u << 0,
  kFaultEscSilent = 1u << 1,
  kFaultSendError = 1u << 2,
  kFaultEscError = 1u << 3,   // an ESC reports a growing error count
};

struct EscFeedback {
  bool seen = false;
  int64_t status_ns = 0;       // reception of its last Status
  int64_t node_status_ns = 0;  // reception of its node's last NodeStatus
  uint8_t node_id = 0;
  double rotor_speed_radps = 0, voltage_v = 0, current_a = 0, temperature_k = 0;
  uint32_t error_count = 0;
  bool online = false;
};

struct MotorDriverStats {
  uint64_t commands = 0, raw_commands_sent = 0, zero_commands_sent = 0, send_errors = 0;
  uint64_t clamped = 0, non_finite = 0, timeouts = 0;
  uint64_t status_received = 0, status_rejected = 0, node_status_received = 0;
  // Lockstep: steps answered, repeated steps not sent again, steps that never reached us.
  uint64_t steps = 0, repeated_steps = 0, skipped_steps = 0;
};

class MotorDriver {
 public:
  MotorDriver(MotorDriverConfig cfg, can::CanPort& port, int64_t start_ns);

  // A new ActuatorCommand: one RawCommand on the bus.
  void on_command(const MotorCommand& c, int64_t now_ns);
  // Lockstep: the ActuatorCommand answering simulator step `step`, stamped sim_ns. One RawCommand
  // for each new step; a step already answered (the simulator sent it again and flightd repeated
  // its answer) sends nothing. True when a RawCommand went out.
  bool on_step_command(const MotorCommand& c, uint64_t step, int64_t sim_ns);
  // A frame from the bus.
  void on_frame(const can::CanFrame& f, int64_t now_ns);
  // Call every few ms: the command timeout, our NodeStatus (1 Hz), the ESCs' liveness.
  void tick(int64_t now_ns);

  uint32_t faults() const { return faults_; }
  uint32_t online_mask() const;
  const std::array<EscFeedback, kMaxMotors>& escs() const { return escs_; }
  const MotorDriverStats& stats() const { return stats_; }
  const can::ReassemblyCounters& reassembly() const { return rx_.counters(); }
  const MotorDriverConfig& config() const { return cfg_; }
  // A human-readable line for each fault that appeared or cleared since the last call.
  std::string take_fault_changes();

 private:
  void send_raw(const std::array<int, kMaxMotors>& raw, int count);
  void send_node_status(int64_t now_ns);
  void update_liveness(int64_t now_ns);

  MotorDriverConfig cfg_;
  can::CanPort& port_;
  can::Reassembler rx_;
  can::TransferIdCounter raw_tid_, node_tid_;
  std::array<EscFeedback, kMaxMotors> escs_{};
  MotorDriverStats stats_;
  int64_t start_ns_, last_command_ns_ = 0, last_node_status_ns_ = 0, last_zero_ns_ = 0;
  bool had_command_ = false, node_status_sent_ = false;
  bool have_step_ = false;
  uint64_t last_step_ = 0;
  uint32_t faults_ = 0, reported_faults_ = 0;
  uint32_t reported_online_ = 0;
};

}  // namespace flight::motors
