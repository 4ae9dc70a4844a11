#pragma once
// The --report directory: summary.json, residuals.csv (held-out windowed residual before and after,
// per channel) and index.html with the plots drawn as inline SVG (no script, no network).
#include <string>

#include <nlohmann/json.hpp>

#include "diagnose.hpp"

namespace flight::modelfit {

std::string write_report(const Diagnosis& d, const nlohmann::json& summary, const std::string& dir);

}  // namespace flight::modelfit
