#pragma once
// What reading a recording found out about it, beside the samples: how its streams were joined,
// how much of the time in the air the diagnosis can use, and what was wrong with the data. A
// verdict drawn from a fraction of a flight, or from data with holes, must say so.
#include <string>
#include <vector>

#include "flight_log.hpp"

namespace flight::modelfit {

// Below this fraction of the airborne time the recording is refused: what is left is not the
// flight the user thinks was diagnosed.
inline constexpr double kMinCoverage = 0.8;
// Less than this much usable time in the air cannot be split into cross-validation blocks that
// each hold a manoeuvre; a verdict from it would be noise.
inline constexpr double kMinUsable_s = 3.0;

struct SourceReport {
  std::string join;          // "step" (lockstep), "time" (real time) or "rows" (CSV)
  std::string state = "recorded state";  // where the states came from (an MCAP's topic)
  double airborne_s = 0.0;   // time in the air the recording covers
  double used_s = 0.0;       // of that, intervals the diagnosis can use
  std::string unusable;      // the longest airborne stretch left out, and why (empty: none)
  std::vector<std::string> warnings;

  [[nodiscard]] double fraction() const { return airborne_s > 0.0 ? used_s / airborne_s : 0.0; }
};

// Time over the intervals whose both ends are airborne.
double airborne_seconds(const std::vector<double>& t, const std::vector<uint8_t>& airborne);

// For a log of one row per sample (a CSV): fills the report's airborne and used time, leaving out
// the intervals that bridge missing rows (longer than a few of the usual interval), and naming
// the longest such hole.
void mask_row_gaps(FlightLog& log, SourceReport& r);

// Empty when the recording covers enough of its airborne time, else the error naming why not.
std::string coverage_error(const std::string& path, const SourceReport& r);

// Empty when the log has enough usable time in the air and drives every rotor of the model.
std::string usable_error(const FlightLog& log, int model_rotors);

}  // namespace flight::modelfit
