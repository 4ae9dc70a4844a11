#pragma once
// A recorded flight, aligned on one time base: what flight-fit reads from an MCAP recording or a
// CSV, and what the synthetic tests write. Sample k holds the state at t[k] and the command held
// from t[k] until t[k+1] (the simulator's lockstep convention; joined on time, the time-weighted
// mean of the commands held over that interval).
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "flight/model/vehicle_model.hpp"

namespace flight::modelfit {

using Rotors = std::array<double, model::kMaxRotors>;

struct FlightLog {
  std::vector<double> t;                         // s, increasing
  std::vector<Eigen::Vector3d> position;         // world ENU, m
  std::vector<Eigen::Vector3d> velocity;         // world, m/s
  std::vector<Eigen::Quaterniond> attitude;      // body -> world
  std::vector<Eigen::Vector3d> omega;            // body rates, rad/s
  std::vector<Rotors> command;                   // rotor speed commands, rad/s
  std::vector<Rotors> speed;                     // measured rotor speeds, rad/s (empty: not recorded)
  std::vector<uint8_t> airborne;                 // 0 while resting on the ground (contact forces act)
  // Optional streams (empty when not recorded; NaN where a sample is missing), carried so that
  // the force and rate channels can come from the IMU instead of differences of the state.
  std::vector<Eigen::Vector3d> accel;            // specific force, body frame, m/s^2
  std::vector<Eigen::Vector3d> gyro;             // body rates measured by the gyro, rad/s
  std::vector<double> battery_v;                 // V
  // Rotor streams the recording carries (0: not said). Fewer than the model has rotors cannot
  // drive it: the missing rotors would read as stopped.
  int rotors = 0;
  // Several flights in one log (join()): the sample each flight begins at, the first being 0.
  // Empty means one flight. Nothing is integrated across a start: the interval that ends at one
  // is left out, and the motor model starts again from that flight's own first sample.
  std::vector<size_t> flight_starts;

  [[nodiscard]] size_t size() const { return t.size(); }
  [[nodiscard]] bool has_speed() const { return !speed.empty(); }
  // Empty when consistent, else what is wrong (lengths, time order, non-finite values).
  [[nodiscard]] std::string check() const;
  // Samples [from, to) as a log of their own.
  [[nodiscard]] FlightLog slice(size_t from, size_t to) const;
  [[nodiscard]] size_t flights() const { return flight_starts.empty() ? 1 : flight_starts.size(); }
  // Whether sample k begins a flight after the first (k > 0).
  [[nodiscard]] bool starts_flight(size_t k) const;
  // The flight sample k belongs to (0-based).
  [[nodiscard]] size_t flight_of(size_t k) const;
};

// The flights one after another on one time axis, each shifted to begin `gap_s` after the one
// before ends; flight_starts says where each begins. An optional stream (speeds, IMU, battery)
// is kept only when every flight has it.
FlightLog join(const std::vector<FlightLog>& flights, double gap_s = 1.0);

}  // namespace flight::modelfit
