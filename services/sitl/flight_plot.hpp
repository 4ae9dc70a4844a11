#pragma once
// An SVG picture of a flight: the path seen from above and x, y, z against time, each against the
// reference, with the mission phases marked. SVG is written directly: it needs no plotting
// library and opens in any browser.
#include <string>
#include <vector>

#include "flight_metrics.hpp"

namespace flight::sitl {

// Returns an empty string on success, otherwise why the file could not be written.
std::string write_flight_plot(const std::string& path, const std::vector<Sample>& samples,
                              const std::vector<PhaseMetrics>& phases, const std::string& title);

}  // namespace flight::sitl
