#pragma once
// ControllerStatus <-> JSON, shared by flightd (status replies) and flightctl (--json output).
#include <nlohmann/json.hpp>

#include "flight/msg/ControllerStatus.h"
#include "flight/rt/histogram.hpp"

namespace flight::daemon {

nlohmann::json status_to_json(const flight::msg::ControllerStatus& s);
const char* flight_mode_name(flight::msg::FlightMode m);
// {"count", "max_us", "p50_us", ..., "buckets": [[upper_edge_us, count], ...]} (non-empty buckets only)
nlohmann::json histogram_to_json(const flight::rt::LatencyHistogram& h);

}  // namespace flight::daemon
