#pragma once
// First order plus dead time between two recorded signals, G(s) = K e^(-L s) / (tau s + 1): the
// low-order model seed 000 identified with MATLAB (its speed loop, 11.7 e^(-0.7 s) / (1.6 s + 1)).
// The output is simulated exactly for an input held between samples and delayed by L (fractional
// delays included, so the cost is continuous in L), plus an output offset y0; K, tau, L, y0 are
// fitted by Ceres from several dead-time starts, with standard errors from its covariance.
#include <string>
#include <vector>

namespace flight::modelfit {

struct FopdtFit {
  bool ok = false;
  std::string message;
  double gain = 0, tau_s = 0, delay_s = 0, offset = 0;
  double gain_se = 0, tau_se = 0, delay_se = 0;
  double rmse = 0;  // of the output residual
  double fit_percent = 0;  // 100 (1 - |y - y_hat| / |y - mean y|), the NRMSE fit MATLAB reports
};

// Output of the model for input u sampled at t (held until the next sample), starting at rest.
std::vector<double> simulate_fopdt(const std::vector<double>& t, const std::vector<double>& u, double gain,
                                   double tau_s, double delay_s, double offset);

FopdtFit fit_fopdt(const std::vector<double>& t, const std::vector<double>& u, const std::vector<double>& y);

}  // namespace flight::modelfit
