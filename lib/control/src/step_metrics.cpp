#include "flight/control/step_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flight::control {

namespace {

StepMetrics metrics(const std::vector<double>& y, double dt, double f, double reference, double band) {
  StepMetrics m;
  if (y.empty()) return m;
  m.final_value = f;
  const double af = std::abs(f);
  if (af > 0.0) {
    double peak = f > 0 ? *std::max_element(y.begin(), y.end()) : *std::min_element(y.begin(), y.end());
    m.overshoot_pct = std::max(0.0, (f > 0 ? peak - f : f - peak) / af * 100.0);
    // First crossings, linearly interpolated between samples.
    auto crossing = [&](double level) {
      for (size_t k = 1; k < y.size(); ++k) {
        const double a = y[k - 1] / f, b = y[k] / f;
        if (a < level && b >= level) return (static_cast<double>(k - 1) + (level - a) / (b - a)) * dt;
      }
      return y.front() / f >= level ? 0.0 : std::nan("");
    };
    m.rise_s = crossing(0.9) - crossing(0.1);
    size_t last_out = 0;
    bool any_out = false;
    for (size_t k = 0; k < y.size(); ++k)
      if (std::abs(y[k] - f) > band * af) last_out = k, any_out = true;
    m.settling_s = any_out ? static_cast<double>(last_out + 1) * dt : 0.0;
    m.settled = std::abs(y.back() - f) <= band * af;
  }
  for (double v : y) m.iae += std::abs(reference - v) * dt;
  return m;
}

}  // namespace

StepMetrics step_metrics(const std::vector<double>& y, double dt, double reference, double band) {
  return metrics(y, dt, y.empty() ? 0.0 : y.back(), reference, band);
}

StepMetrics step_metrics_about(const std::vector<double>& y, double dt, double final_value, double band) {
  return metrics(y, dt, final_value, final_value, band);
}

std::vector<double> discrete_step(const StateSpace& d, int samples, Eigen::Index in, Eigen::Index out) {
  if (in < 0 || in >= d.B.cols() || out < 0 || out >= d.C.rows()) throw std::invalid_argument("discrete_step: index");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(d.A.rows());
  std::vector<double> y;
  y.reserve(static_cast<size_t>(std::max(samples, 0)));
  const Eigen::VectorXd b = d.B.col(in);
  const double dd = d.D.size() ? d.D(out, in) : 0.0;
  for (int k = 0; k < samples; ++k) {
    y.push_back(d.C.row(out).dot(x) + dd);
    x = d.A * x + b;
  }
  return y;
}

}  // namespace flight::control
