// Lockstep through CAN: which RawCommand answers simulator step k, with nothing added to the
// DroneCAN wire format (a RawCommand carries no step number).
//
// In lockstep flight-motors sends exactly one RawCommand transfer per step, from step 0 on, and
// nothing else on that type (motor_driver.hpp); a DroneCAN publisher's transfer ID advances by
// one (mod 32) with each transfer. So the (k+1)-th RawCommand transfer the ESCs receive answers
// step k, and its transfer ID is k mod 32. The simulator publishes step k + 1 only after it has
// taken the answer to step k, so at most one transfer can be on its way at any time, and the
// 5-bit ID cannot wrap around unseen. Each of these breaks the pairing for good, and the
// simulator then stops the flight saying why instead of driving the motors with another step's
// command:
//  - a transfer ID that is not the next one: transfers lost on the bus, or a sender that started
//    again (its IDs restart at 0);
//  - a transfer already waiting when its step has not been published yet: sent out of turn;
//  - RawCommand from a second node;
//  - values that are not what flight-motors makes of the step's ActuatorCommand (compare_answer).
// A transfer that never comes is not detected here but by the step loop's timeout, which names it.
#pragma once
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>

#include "flight/can/esc_calibration.hpp"
#include "simulated_escs.hpp"

namespace flight::sim {

class RawCommandSteps {
 public:
  enum class Result { ok, timeout, broken };

  // From the CAN receiver: the next RawCommand transfer the ESCs took.
  void put(const RawCommandTransfer& t);
  // From the step loop, steps in order: the transfer answering `step`, waiting up to `timeout`.
  // broken: *why says how the pairing broke (and stays broken).
  Result take(uint64_t step, std::chrono::milliseconds timeout, RawCommandTransfer& out, std::string& why);
  uint64_t received() const;
  void close();

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<RawCommandTransfer> pending_;  // received, not taken yet: the first answers step taken_
  uint64_t received_ = 0, taken_ = 0;
  int source_ = -1;
  std::string broken_;
  bool closed_ = false;
};

// The raw values flight-motors sends for an ActuatorCommand, by its rules (motor_driver.cpp):
// disarmed, beyond `count` or non-finite gives 0; a speed is clamped into the calibration's range.
std::array<int, kMaxEscs> raw_for(const can::EscCalibration& cal, bool armed, const double* rotor_speed_radps, int count,
                                  int escs);
// "" when `t` carries `expected` for the first `escs` ESCs (within one raw step, for rounding),
// else which ESC differs and how.
std::string compare_answer(const RawCommandTransfer& t, const std::array<int, kMaxEscs>& expected, int escs, uint64_t step);

}  // namespace flight::sim
