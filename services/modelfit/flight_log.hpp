#pragma once
// A recorded flight, aligned on one time base: what flight-fit reads from an MCAP recording or a
// CSV, and what the synthetic tests write. Sample k holds the state at t[k] and the command sent at
// t[k], held until t[k+1] (the simulator's lockstep convention, and a zero-order hold otherwise).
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

  [[nodiscard]] size_t size() const { return t.size(); }
  [[nodiscard]] bool has_speed() const { return !speed.empty(); }
  // Empty when consistent, else what is wrong (lengths, time order, non-finite values).
  [[nodiscard]] std::string check() const;
  // Samples [from, to) as a log of their own.
  [[nodiscard]] FlightLog slice(size_t from, size_t to) const;
};

}  // namespace flight::modelfit
