#pragma once
// Locates the mismatch: per channel, the time segments where the nominal residual, averaged over a
// short window, stands above the noise floor; and the regime variable (altitude, speed, command
// rate, time in flight, thrust) that best tells those segments from the rest of the flight, scored
// by the area under the ROC curve (0.5: no better than chance).
#include <string>
#include <utility>
#include <vector>

#include "effect_fit.hpp"
#include "replay.hpp"

namespace flight::modelfit {

struct ChannelMismatch {
  std::string channel;
  std::vector<std::pair<double, double>> segments;  // [t0, t1] in the recording's time, s
  std::string regime;                                // e.g. "low altitude"
  std::string regime_variable;                       // its variable's key, e.g. "altitude_m" (empty: none)
  double regime_auc = 0.5;
  double fraction = 0.0;                             // of the valid flight inside the segments
};

// The regime variables per interval, by key: altitude_m, speed_mps, command_rate_radps2, time_s,
// thrust_command (sum of squared speed commands, rad^2/s^2).
struct RegimeSeries {
  std::string key;
  std::vector<double> value;
};
std::vector<RegimeSeries> regime_series(const Replay& r);

// Moving average of x over a window of w samples on the intervals where valid is set.
std::vector<double> window_mean(const std::vector<double>& x, const std::vector<uint8_t>& valid, size_t w);

// window_s: averaging window; threshold: multiple of the averaged noise floor.
std::vector<ChannelMismatch> locate(const Replay& r, const std::vector<double>& nominal_residual, const Weights& w,
                                    double window_s, double threshold);

}  // namespace flight::modelfit
