#pragma once
// An SVG picture of a flight: the path seen from above and x, y, z against time, each against the
// reference, with the mission phases marked. SVG is written directly: it needs no plotting
// library and opens in any browser.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "flight_metrics.hpp"

namespace flight::sitl {

// Returns an empty string on success, otherwise why the file could not be written.
std::string write_flight_plot(const std::string& path, const std::vector<Sample>& samples,
                              const std::vector<PhaseMetrics>& phases, const std::string& title);

}  // namespace flight::sitl

namespace flight::sitl {

struct VehicleTrack {
  std::string name;
  std::vector<std::pair<double, std::array<double, 3>>> points;  // (t_s, truth position)
};

// A formation: every vehicle's y and x against time, the path seen from above, and the smallest
// distance between any two against time with the safety distance marked.
std::string write_formation_plot(const std::string& path, const std::vector<VehicleTrack>& vehicles,
                                 const std::vector<std::pair<double, double>>& separation, double safety_m,
                                 const std::string& title);

}  // namespace flight::sitl
