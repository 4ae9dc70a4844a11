#pragma once
// ControllerStatus <-> JSON, shared by flightd (status replies) and flightctl (--json output).
#include <nlohmann/json.hpp>

#include "flight/msg/ControllerStatus.h"

namespace flight::daemon {

nlohmann::json status_to_json(const flight::msg::ControllerStatus& s);
const char* flight_mode_name(flight::msg::FlightMode m);

}  // namespace flight::daemon
