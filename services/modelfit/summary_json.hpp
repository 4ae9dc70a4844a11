#pragma once
// The JSON summary of a diagnosis. Stable keys: mismatch, effects, heldout, verdict; the rest
// (candidates, noise_floor) is evidence and may grow.
#include <nlohmann/json.hpp>

#include "diagnose.hpp"
#include "tf_fit.hpp"

namespace flight::modelfit {

nlohmann::json to_json(const Diagnosis& d);
nlohmann::json to_json(const FopdtFit& f);

}  // namespace flight::modelfit
