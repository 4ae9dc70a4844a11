#pragma once
// Step-response figures of a sampled response, and the step response of a discrete system.
#include <vector>
#include "flight/control/lti.hpp"

namespace flight::control {

struct StepMetrics {
  double final_value = 0.0;
  double overshoot_pct = 0.0;  // (peak - final) / |final| * 100, against the final value
  double rise_s = 0.0;         // from 10 % to 90 % of the final value
  double settling_s = 0.0;     // last time outside +-2 % of the final value (0 if never)
  double iae = 0.0;            // sum |reference - y| dt
  bool settled = false;        // inside the band at the end of the record
};

// y[k] sampled every dt from the step at t = 0; reference is what the IAE is measured against.
StepMetrics step_metrics(const std::vector<double>& y, double dt, double reference = 1.0, double band = 0.02);
// The same figures against a given final value (the reference a loop with integral action must
// reach) instead of the record's last sample: overshoot, rise and the settling band are measured
// against it, and so is the IAE; `settled` then means the record ends inside that band.
StepMetrics step_metrics_about(const std::vector<double>& y, double dt, double final_value, double band = 0.02);

// Response of output `out` of x+ = A x + B u, y = C x + D u to a unit step on input `in`, from rest.
std::vector<double> discrete_step(const StateSpace& d, int samples, Eigen::Index in = 0, Eigen::Index out = 0);

}  // namespace flight::control
