#include "ground_pattern.hpp"

#include <cmath>

namespace flight::ground {

std::string check_pattern(const PatternConfig& c) {
  for (double v : {c.start_m[0], c.start_m[1], c.start_m[2], c.direction[0], c.direction[1], c.speed_mps, c.amplitude_m,
                   c.period_s, c.start_after_s, c.yaw_rad})
    if (!std::isfinite(v)) return "pattern: every number must be finite";
  if (std::hypot(c.direction[0], c.direction[1]) < 1e-9) return "pattern: the direction must not be zero";
  if (!(c.period_s > 0.0)) return "pattern: the period must be positive";
  if (c.start_after_s < 0.0) return "pattern: start-after must be >= 0";
  return {};
}

bool parse_pattern_kind(const std::string& s, PatternConfig::Kind& out) {
  if (s == "hold") out = PatternConfig::hold;
  else if (s == "line") out = PatternConfig::line;
  else if (s == "sine") out = PatternConfig::sine;
  else return false;
  return true;
}

GroundPattern::GroundPattern(const PatternConfig& c, const mission::Mission* mission) : c_(c), mission_(mission) {
  const double n = std::hypot(c.direction[0], c.direction[1]);
  if (n > 0) dir_ = {c.direction[0] / n, c.direction[1] / n};
}

GroundReference GroundPattern::at(double t_s) const {
  GroundReference r;
  r.position_m = c_.start_m;
  r.yaw_rad = c_.yaw_rad;
  const double s = t_s - c_.start_after_s;
  if (s <= 0.0) return r;
  if (mission_) {
    const auto m = mission_->reference(s, c_.start_m);
    r.position_m = m.position_m;
    r.velocity_mps = m.velocity_mps;
    r.yaw_rad = m.yaw_rad;
    return r;
  }
  if (c_.kind == PatternConfig::hold) return r;
  // Along the direction at constant speed; the sine goes sideways (left of the direction).
  const std::array<double, 2> side{-dir_[1], dir_[0]};
  const double w = 2.0 * M_PI / c_.period_s;
  const double a = c_.kind == PatternConfig::sine ? c_.amplitude_m : 0.0;
  const double lat = a * std::sin(w * s), lat_v = a * w * std::cos(w * s);
  for (int i = 0; i < 2; ++i) {
    r.position_m[i] += dir_[i] * c_.speed_mps * s + side[i] * lat;
    r.velocity_mps[i] = dir_[i] * c_.speed_mps + side[i] * lat_v;
  }
  return r;
}

}  // namespace flight::ground
