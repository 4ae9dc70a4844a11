#pragma once
// Fixed-structure H-infinity tuning of seed 002's LPF-PID: choose (Kp, Ki, Kd, N, Tf) to minimise
// gamma = || [W1 S; W2 U; W3 T] ||_inf (eq. 21-24) with the closed loop stable. The norm is a max
// over frequency, so the optimiser (Ceres' L-BFGS, on the logarithms of the five parameters so
// that they stay positive and scale alike) sees a smooth stand-in, a p-norm over a logarithmic
// frequency grid; gamma is then measured on a finer grid. An unstable candidate is rejected (the
// line search backs off), so the result is stable if the start is.
#include <string>

#include "flight/control/siso_loop.hpp"

namespace flight::design {

struct LpfPidParams {
  double kp = 0.0, ki = 0.0, kd = 0.0, n_s = 0.0, tf_s = 0.0;
};

struct Weights {
  control::TransferFunction w1, w2, w3;
};

struct HinfTuning {
  LpfPidParams params;
  double gamma_start = 0.0, gamma = 0.0;
  bool stable = false;
  std::string message;  // the optimiser's summary line
};

// Every closed-loop pole of r -> y in the open left half plane.
bool closed_loop_stable(const control::TransferFunction& g, const LpfPidParams& p);
// gamma of eq. 24 on a fine grid (1e-5 .. 1e5 rad/s).
double mixed_sensitivity_gamma(const control::TransferFunction& g, const LpfPidParams& p, const Weights& w);

HinfTuning tune_lpf_pid_hinf(const control::TransferFunction& g, const Weights& w, const LpfPidParams& start,
                             int max_iterations = 200);

}  // namespace flight::design
