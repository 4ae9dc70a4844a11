// Rotor speed <-> DroneCAN RawCommand value. An ESC's raw command is a throttle fraction
// (8191 = full), not a speed; the map between the two is measured on a thrust stand and given
// as a piecewise-linear table of (rotor speed, raw) points. flight-motors uses it forwards and
// the simulated ESCs backwards, so the simulated flight sees the same quantisation as a real one.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace flight::can {

class EscCalibration {
 public:
  // Linear from (0, 0) to (max_speed, 8191): what an ESC in closed-loop speed mode does.
  static EscCalibration linear(double max_rotor_speed_radps);
  // Points sorted by speed, both columns strictly increasing, raw within 0..8191, at least two;
  // "" on success, else why not.
  static std::string from_points(std::vector<std::pair<double, double>> points, EscCalibration& out);

  // Speeds below the first point give its raw value (0 for the linear map), above the last the last.
  int to_raw(double rotor_speed_radps) const;
  double to_speed(int raw) const;
  double max_speed() const { return pts_.back().first; }

 private:
  std::vector<std::pair<double, double>> pts_;  // (speed rad/s, raw)
};

}  // namespace flight::can
