#include "summary_text.hpp"

#include <cmath>
#include <cstdio>
#include <set>

namespace flight::modelfit {

namespace {

std::string format(const char* fmt, double a) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, a);
  return b;
}

// A value with its standard error, at the error's precision (two significant digits of it).
std::string with_error(double v, double se) {
  if (!std::isfinite(se) || se <= 0.0) return format("%.4g", v);
  const int digits = std::max(0, 1 - static_cast<int>(std::floor(std::log10(se))));
  char b[96];
  std::snprintf(b, sizeof b, "%.*f ± %.*f", digits, v, digits, se);
  return b;
}

}  // namespace

std::string summary_text(const Diagnosis& d, const SourceReport& c) {
  std::string s;
  char line[256];
  std::snprintf(line, sizeof line, "used %.1f s of %.1f s in the air (%.0f %%, joined by %s); state from %s, force from %s, torque from %s\n",
                c.used_s, c.airborne_s, 100.0 * c.fraction(), c.join.c_str(), c.state.c_str(), d.sources.force.c_str(),
                d.sources.torque.c_str());
  s += line;
  s += d.missing_physics ? "verdict: missing physics\n" : "verdict: no missing physics\n";
  for (const auto& e : d.effects) {
    s += "  " + e.name + ":";
    for (const auto& [k, v] : e.params) {
      const auto se = e.stderr_.find(k);
      s += " " + k + " " + with_error(v, se == e.stderr_.end() ? NAN : se->second);
    }
    s += "\n";
  }
  if (d.missing_physics) {
    std::snprintf(line, sizeof line, "held-out improvement: %.3f over the mismatch, %.3f over the whole flight\n", d.improvement,
                  d.improvement_whole);
    s += line;
    s += "  channel           windowed RMS before -> after (noise floor)\n";
    for (const auto& ch : d.channels) {
      std::snprintf(line, sizeof line, "  %-16s  %10.4g -> %-10.4g (%.3g)\n", ch.c_str(), d.rmse_before.at(ch), d.rmse_after.at(ch),
                    d.noise_floor.at(ch));
      s += line;
    }
  }
  // The candidates that were judged and refused, each once (its last round), by BIC gain.
  std::set<std::string> shown;
  int n = 0;
  for (auto it = d.candidates.rbegin(); it != d.candidates.rend() && n < 5; ++it) {
    const auto& k = *it;
    if (k.accepted || k.rule.empty() || k.rule == "not_identifiable" || k.rule == "needs_another" ||
        k.rule == "lower_bic_than_accepted" || k.rule == "not_validated" || k.rule == "bic" || !shown.insert(k.name).second)
      continue;
    if (n++ == 0) s += "refused:\n";
    s += "  " + k.name + " (" + k.rule + "): " + k.note + "\n";
  }
  return s;
}

}  // namespace flight::modelfit
