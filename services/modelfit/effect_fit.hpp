#pragma once
// Fits a set of catalogue effects to a replay with Ceres: Levenberg-Marquardt on the residuals of
// every channel divided by that channel's noise floor, over the intervals a mask selects, within the
// parameters' physical bounds; standard errors from the Ceres covariance of the estimate, scaled by
// the reduced chi-square so that a misjudged noise floor does not make them too small.
#include <string>
#include <vector>

#include "catalogue.hpp"
#include "replay.hpp"

namespace flight::modelfit {

struct Weights {
  std::vector<double> sigma;  // per channel: noise floor
};

// Per-channel noise floor of a residual: the robust spread of its changes over the channel's
// noise lag (1.4826 MAD / sqrt 2), which a smooth systematic error hardly touches.
Weights noise_floor(const Replay& r, const std::vector<double>& res);

struct FitResult {
  bool ok = false;
  std::string message;
  std::vector<double> params;  // concatenated over the set, in catalogue parameter order
  std::vector<double> stderr_;
  double chi2 = 0.0;           // sum of squared weighted residuals on the fitted intervals
  size_t residuals = 0;
  model::ModelEffects effects;
};

// Effects for parameters p of the effects in set (in order).
model::ModelEffects effects_of(const std::vector<const EffectSpec*>& set, const std::vector<double>& p);

// Weighted chi-square of effects over the intervals where mask is set.
double chi2(const Replay& r, const model::ModelEffects& e, const Weights& w, const std::vector<uint8_t>& mask,
            size_t* count = nullptr);

struct FitOptions {
  bool covariance = true;
  int max_iterations = 50;
  // Where to start, one vector per effect in the set; empty: every start of the catalogue.
  std::vector<std::vector<double>> start;
};

FitResult fit_effects(const Replay& r, const std::vector<const EffectSpec*>& set, const Weights& w,
                      const std::vector<uint8_t>& mask, const FitOptions& opts);

}  // namespace flight::modelfit
