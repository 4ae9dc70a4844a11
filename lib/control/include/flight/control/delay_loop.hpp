#pragma once
// Loops with a pure time delay, handled exactly rather than by a Pade model: the ultimate gain of
// a P controller around g(s) e^(-s L) (the Ziegler-Nichols experiment of seed 000), and the step
// response of a retarded linear system
//   x'(t) = A x(t) + Ad x(t - L) + B u(t) + Bd u(t - L),   y = C x(t),
// which covers a unity-feedback loop around g(s) e^(-s L) and cascades of such loops.
// Design-time code: it allocates.
#include <vector>

#include <Eigen/Core>

#include "flight/control/siso_loop.hpp"

namespace flight::control {

struct UltimatePoint {
  bool found = false;        // the phase reaches -180 degrees inside the searched band
  double gain = 0.0;         // Kcr = 1 / |g(j w)| there
  double period_s = 0.0;     // Tcr = 2 pi / w
  double frequency_rad_s = 0.0;
};

// The lowest frequency in [w_min, w_max] where the phase of g(j w) e^(-j w L), unwrapped from
// w_min, reaches -180 degrees, and the P gain that puts the loop there (the loop is then on the
// edge of stability if it is stable for smaller gains, which the caller should know).
UltimatePoint ultimate_gain(const TransferFunction& g, double delay_s, double w_min = 1e-3, double w_max = 1e4);

struct DelaySystem {
  Eigen::MatrixXd A, Ad, B, Bd, C;  // B, Bd: n x 1; C: 1 x n
  double delay_s = 0.0;
};

// Unit-step response from rest (u = 1 from t = 0, 0 before), sampled every dt up to t_end: the
// undelayed part exactly (zero-order hold, u is a step), the delayed state by the trapezoid rule
// over each step (second order in dt). The delay must be a whole number (>= 1) of dt.
// Throws std::invalid_argument otherwise.
std::vector<double> step_response(const DelaySystem& s, double dt, double t_end);

// r -> y of the unity-feedback loop around g(s) e^(-s L), g strictly proper:
// x' = A x - B C x(t - L) + B r(t - L), y = C x.
DelaySystem delayed_unity_feedback(const TransferFunction& g, double delay_s);

}  // namespace flight::control
