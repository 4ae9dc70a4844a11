#pragma once
// The JSON summary of a diagnosis. Stable keys: mismatch, effects, heldout, verdict, channels
// (force: accelerometer or velocity_difference, torque: gyro or rate_difference, with the IMU's
// estimated biases and noise), and from flight-fit coverage and warnings; the rest (candidates,
// noise_floor) is evidence and may grow.
#include <nlohmann/json.hpp>

#include "diagnose.hpp"
#include "source_report.hpp"
#include "tf_fit.hpp"

namespace flight::modelfit {

nlohmann::json to_json(const Diagnosis& d);
nlohmann::json to_json(const FopdtFit& f);
// How much of the airborne time a recording gave the diagnosis, and by which join.
nlohmann::json coverage_json(const SourceReport& r);

}  // namespace flight::modelfit
