#pragma once
// What flight-sitl reports about failsafes and the ground station: flightd's events read back
// from its log (each event once, with its loop time), and the vehicle's distance from the ground
// station over the flight (at the setpoint-link loss, at the end, at most, and a 10 Hz series).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flight::sitl {

struct TruthPoint {
  int64_t stamp_ns;
  std::array<double, 3> p;
  double rotor_dev_radps = 0.0;  // RMS over the rotors of their speed less the hover speed
};

// [{t_s, text}] from flightd's "event at T s: text" lines; t_s relative to t0_ns.
nlohmann::json read_flightd_events(const std::string& log_path, int64_t t0_ns);

// {station_m, max_distance_m, final_distance_m, final_position_m, setpoint_loss_t_s,
//  distance_at_setpoint_loss_m, distance_series}; the loss is the first "setpoint link lost ("
// event (-1 when none).
nlohmann::json ground_report(const std::vector<TruthPoint>& truth, const nlohmann::json& events,
                             const std::array<double, 3>& station, int64_t t0_ns);

}  // namespace flight::sitl
