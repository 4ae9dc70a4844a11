#include "source_report.hpp"

#include <algorithm>
#include <cstdio>

namespace flight::modelfit {

namespace {
std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}
}  // namespace

double airborne_seconds(const std::vector<double>& t, const std::vector<uint8_t>& airborne) {
  double s = 0.0;
  for (size_t k = 0; k + 1 < t.size(); ++k)
    if (airborne[k] && airborne[k + 1]) s += t[k + 1] - t[k];
  return s;
}

void mask_row_gaps(FlightLog& log, SourceReport& r) {
  const size_t n = log.size();
  r.airborne_s = airborne_seconds(log.t, log.airborne);
  std::vector<double> d;
  for (size_t k = 1; k < n; ++k) d.push_back(log.t[k] - log.t[k - 1]);
  if (!d.empty()) {
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    // Differences over a hole average the motion across it: a few missing rows in a row still
    // give a usable derivative, more do not.
    const double longest_ok = 5.0 * d[d.size() / 2];
    double worst = 0.0;
    std::vector<uint8_t> keep = log.airborne;
    for (size_t k = 0; k + 1 < n; ++k) {
      const double h = log.t[k + 1] - log.t[k];
      if (h <= longest_ok || !log.airborne[k] || !log.airborne[k + 1]) continue;
      keep[k] = 0;
      if (h > worst) worst = h, r.unusable = fmt("%.2f s from t = %.2f s with no row that can be read", h, log.t[k]);
    }
    log.airborne = keep;
  }
  r.used_s = airborne_seconds(log.t, log.airborne);
}

std::string coverage_error(const std::string& path, const SourceReport& r) {
  if (r.airborne_s <= 0.0) return path + ": the vehicle is never in the air in this recording";
  if (r.fraction() >= kMinCoverage) return {};
  std::string e = path + ": only " + fmt("%.1f s of the %.1f s in the air (%.0f %%)", r.used_s, r.airborne_s, 100.0 * r.fraction()) +
                  " can be used, at least " + fmt("%.0f %%", 100.0 * kMinCoverage) + " are needed";
  if (!r.unusable.empty()) e += "; the longest stretch left out: " + r.unusable;
  return e;
}

std::string usable_error(const FlightLog& log, int model_rotors) {
  if (log.rotors > 0 && log.rotors < model_rotors)
    return "the recording commands " + std::to_string(log.rotors) + " rotors but the model has " +
           std::to_string(model_rotors) + ": the others would read as stopped";
  const double used = airborne_seconds(log.t, log.airborne);
  if (used < kMinUsable_s)
    return "only " + fmt("%.2f s", used) + " of usable flight in the air, at least " + fmt("%.0f s", kMinUsable_s) +
           " are needed for a diagnosis";
  return {};
}

}  // namespace flight::modelfit
