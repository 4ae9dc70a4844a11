#pragma once
// PID in the ideal (ISA) form of seed 000 eq. 15: u = Kp (e + 1/Ti int e dt + Td de/dt).
// The derivative acts on the measurement's rate when one is given (no derivative kick on setpoint
// steps) and the integrator is clamped (anti-windup). No allocation; safe in step().
#include <algorithm>
#include <cmath>
#include <limits>

namespace flight::control {

struct PidGains {
  double kp = 0.0;
  double ti_s = std::numeric_limits<double>::infinity();  // infinity: no integral action
  double td_s = 0.0;
  double integral_limit = std::numeric_limits<double>::infinity();  // |Kp/Ti int e| bound
  double output_limit = std::numeric_limits<double>::infinity();
};

class Pid {
 public:
  Pid() = default;
  explicit Pid(const PidGains& g) : g_(g) {}

  // error = reference - measurement; error_rate = d(error)/dt, supplied by the caller (usually
  // the reference rate minus the measured rate, so no numerical differentiation is needed).
  double update(double error, double error_rate, double dt) {
    if (std::isfinite(g_.ti_s) && g_.ti_s > 0.0) {
      integral_ += g_.kp / g_.ti_s * error * dt;
      integral_ = std::clamp(integral_, -g_.integral_limit, g_.integral_limit);
    }
    const double u = g_.kp * (error + g_.td_s * error_rate) + integral_;
    return std::clamp(u, -g_.output_limit, g_.output_limit);
  }

  // Bumpless transfer: choose the integrator so that update() would now return `output`.
  void preset(double output, double error, double error_rate) {
    integral_ = std::clamp(output - g_.kp * (error + g_.td_s * error_rate), -g_.integral_limit,
                           g_.integral_limit);
  }
  void reset() { integral_ = 0.0; }
  [[nodiscard]] double integral() const { return integral_; }
  [[nodiscard]] const PidGains& gains() const { return g_; }

 private:
  PidGains g_;
  double integral_ = 0.0;
};

}  // namespace flight::control
