#pragma once
// Reads a FlightLog from one of our MCAP recordings (flight-recorder): the state from
// flight/plant_truth (or flight/state_estimate when there is no truth, or when asked), the
// commands from flight/actuator_command joined on the lockstep step, or on time when the steps do
// not pair (real time: time_join.hpp), the measured rotor speeds from flight/motor_feedback, and
// the accelerometer and gyro from flight/imu_sample (the sample of a state's step, or nearest to
// its time).
#include <string>

#include "flight_log.hpp"
#include "source_report.hpp"

namespace flight::modelfit {

struct McapSourceOptions {
  bool use_estimate = false;  // state from the estimator instead of the plant truth
  // The state from the estimator whenever the recording has one, else the truth: what flight-fit
  // does unless told --truth, as a real vehicle records no truth and the estimate is what it has.
  bool estimate_when_recorded = false;
  bool use_speeds = true;     // measured rotor speeds when recorded
  // The IMU (flight/imu_sample) for the force and rate channels. automatic: with the estimate,
  // which is what a vehicle records, and not with the simulator's truth, whose states are exact
  // and would only gain the sensor's noise.
  enum class Imu { automatic, on, off };
  Imu imu = Imu::automatic;
  // The vehicle namespace to read ("v1" reads v1/flight/...). Empty: the recording's only one
  // (none, or a single vehicle's); a recording of several vehicles must be told which.
  std::string vehicle;
};

// Fails when less than kMinCoverage of the airborne time can be used; the report says how much
// was, by which join, and what else was wrong (a recording cut short).
std::string load_mcap(const std::string& path, const McapSourceOptions& opts, FlightLog& out, SourceReport& report);
std::string load_mcap(const std::string& path, const McapSourceOptions& opts, FlightLog& out);

// Writes a FlightLog as an MCAP recording with the topics flight-recorder writes (truth, commands,
// motor feedback, the IMU when the log has it), in lockstep steps: what a test needs to check the reader without flying.
std::string write_mcap(const FlightLog& log, const std::string& path);

}  // namespace flight::modelfit
