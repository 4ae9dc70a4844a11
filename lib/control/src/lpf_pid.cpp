#include "flight/control/lpf_pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flight::control {

const char* lpf_pid_gains_problem(const LpfPidGains& g) {
  if (!std::isfinite(g.kp) || !std::isfinite(g.ki) || !std::isfinite(g.kd)) return "kp, ki and kd must be finite";
  if (!std::isfinite(g.n_s) || g.n_s < 0.0) return "n_s must be >= 0";
  if (g.kd != 0.0 && !(g.n_s > 0.0)) return "a derivative term needs a filter time constant n_s > 0";
  if (!std::isfinite(g.tf_s) || g.tf_s < 0.0) return "tf_s must be >= 0";
  if (!std::isfinite(g.derivative_weight)) return "derivative_weight must be finite";
  if (!(g.integral_limit >= 0.0) || !(g.output_limit > 0.0)) return "integral_limit >= 0 and output_limit > 0";
  return "";
}

LpfPid::LpfPid(const LpfPidGains& g, double period_s) : g_(g), t_(period_s) {
  if (const char* why = lpf_pid_gains_problem(g); *why) throw std::invalid_argument(why);
  if (!(period_s > 0.0) || !std::isfinite(period_s)) throw std::invalid_argument("period must be positive");
  // 1/(Tf s + 1) with s = 2/T (z - 1)/(z + 1). Tf = 0 is the identity (af = 0, and update()
  // takes y directly).
  if (g.tf_s > 0.0) {
    af_ = (2.0 * g.tf_s - t_) / (2.0 * g.tf_s + t_);
    bf_ = t_ / (2.0 * g.tf_s + t_);
  }
  // Kd s/(N s + 1) likewise.
  if (g.kd != 0.0) {
    ad_ = (2.0 * g.n_s - t_) / (2.0 * g.n_s + t_);
    bd_ = 2.0 * g.kd / (2.0 * g.n_s + t_);
  }
}

void LpfPid::prime(double r, double y) {
  yf_ = y_prev_ = y;
  e_prev_ = r - y;
  s_prev_ = g_.derivative_weight * r - y;
  d_ = 0.0;
  integ_ = 0.0;
  primed_ = true;
}

double LpfPid::update(double r, double y) {
  if (!primed_) prime(r, y);
  yf_ = g_.tf_s > 0.0 ? af_ * yf_ + bf_ * (y + y_prev_) : y;
  y_prev_ = y;
  const double e = r - yf_;
  const double s = g_.derivative_weight * r - yf_;
  d_ = ad_ * d_ + bd_ * (s - s_prev_);
  s_prev_ = s;
  double integ = std::clamp(integ_ + 0.5 * g_.ki * t_ * (e + e_prev_), -g_.integral_limit, g_.integral_limit);
  e_prev_ = e;
  double u = g_.kp * e + integ + d_;
  if (std::abs(u) > g_.output_limit && e * u > 0.0 && std::abs(integ) > std::abs(integ_)) {
    // Saturated and the integral would push further: keep the integral where it was.
    u -= integ - integ_;
    integ = integ_;
  }
  integ_ = integ;
  return std::clamp(u, -g_.output_limit, g_.output_limit);
}

void LpfPid::preset(double output, double r, double y, double dy_dt) {
  primed_ = true;
  const double rate = std::isfinite(dy_dt) ? dy_dt : 0.0;
  // A ramp y = y0 + rate t through the Tustin low-pass settles at y - Tf rate (its continuous
  // lag, reproduced exactly); start there so the next update continues it.
  y_prev_ = y - rate * t_;
  const double yf_after = y - g_.tf_s * rate;
  yf_ = y_prev_ - g_.tf_s * rate;  // the same lag one period earlier
  const double e = r - yf_after;
  // The filtered derivative of a ramp is Kd times its slope: state d = Kd s', previous s one
  // period back, so that the next update returns Kd s' again.
  const double s_rate = -rate;
  d_ = g_.kd * s_rate;
  s_prev_ = g_.derivative_weight * r - yf_after - s_rate * t_;
  e_prev_ = e;
  // The next update adds Ki T e (Tustin with e_prev = e) to the integral.
  integ_ = std::clamp(output - g_.kp * e - g_.kd * s_rate - g_.ki * t_ * e, -g_.integral_limit, g_.integral_limit);
}

void LpfPid::shift_integral(double delta) {
  integ_ = std::clamp(integ_ + delta, -g_.integral_limit, g_.integral_limit);
}

}  // namespace flight::control
