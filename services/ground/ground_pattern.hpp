#pragma once
// The reference a ground station streams: a built-in pattern (a line, or a line with a sideways
// sinusoid: seed 004's moving reference) or a mission file (lib/mission), both as functions of
// the time since the stream started. Before start_after_s the reference rests at `start`, so
// that the vehicle can take off and settle before the reference begins to move.
#include <array>
#include <string>

#include "flight/mission/mission.hpp"

namespace flight::ground {

struct PatternConfig {
  enum Kind { hold, line, sine } kind = sine;
  std::array<double, 3> start_m{0, 0, 1};
  std::array<double, 2> direction{1, 0};  // horizontal, normalised by the pattern
  double speed_mps = 1.0;
  double amplitude_m = 0.5;  // sine: sideways
  double period_s = 4.0;     // sine
  double start_after_s = 0.0;
  double yaw_rad = 0.0;
};

struct GroundReference {
  std::array<double, 3> position_m{};
  std::array<double, 3> velocity_mps{};
  double yaw_rad = 0.0;
};

// "" or why the pattern cannot be flown (non-finite numbers, a zero direction, ...).
std::string check_pattern(const PatternConfig& c);
bool parse_pattern_kind(const std::string& s, PatternConfig::Kind& out);

class GroundPattern {
 public:
  explicit GroundPattern(const PatternConfig& c, const mission::Mission* mission = nullptr);
  [[nodiscard]] GroundReference at(double t_s) const;

 private:
  PatternConfig c_;
  const mission::Mission* mission_;
  std::array<double, 2> dir_{1, 0};
};

}  // namespace flight::ground
