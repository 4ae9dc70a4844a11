#pragma once
// Design-time SISO transfer functions and the feedback loop of seed 002's Fig. 3: the controller
// K acts on e = r - F y, the plant G gives y, so that r -> y is G K / (1 + G K F) (eq. 23). Used to
// reproduce the paper's step responses from its printed models and gains; allocates, not for step().
#include <complex>
#include <vector>

#include "flight/control/lti.hpp"

namespace flight::control {

// Coefficients in descending powers of s: {1, 2, 3} is s^2 + 2 s + 3.
struct TransferFunction {
  std::vector<double> num, den;
};

// Value at a complex frequency s (Horner).
std::complex<double> evaluate(const std::vector<double>& poly, std::complex<double> s);
std::complex<double> evaluate(const TransferFunction& tf, std::complex<double> s);

// The mixed-sensitivity norm of eq. 24, || [W1 S; W2 U; W3 T] ||_inf with S = 1/(1 + G K F),
// U = K S, T = G K S (eq. 21-23), as the largest value on a logarithmic grid of frequencies
// (w_min..w_max rad/s). `at_rad_s` (optional) receives where it is reached.
double mixed_sensitivity_norm(const TransferFunction& g, const TransferFunction& k, const TransferFunction& f,
                              const TransferFunction& w1, const TransferFunction& w2, const TransferFunction& w3,
                              double w_min, double w_max, int points, double* at_rad_s = nullptr);

std::vector<double> poly_mul(const std::vector<double>& a, const std::vector<double>& b);

// Kp + Ki/s + Kd s/(N s + 1), eq. 19 (N a time constant, s).
TransferFunction lpf_pid_tf(double kp, double ki, double kd, double n_s);
// 1/(Tf s + 1), eq. 20; Tf = 0 gives 1.
TransferFunction lowpass_tf(double tf_s);

// Controllable canonical realisation of a proper transfer function. Throws std::invalid_argument
// if it is improper or the leading denominator coefficient is zero.
StateSpace realise(const TransferFunction& tf);

// r -> y of the loop above (G strictly proper), each block realised on its own so that the
// closed loop is built from small, well-conditioned pieces rather than one high-order polynomial.
StateSpace closed_loop(const TransferFunction& g, const TransferFunction& k, const TransferFunction& f);

// Unit-step response of a continuous system (input 0, output 0), sampled every dt up to t_end,
// by the exact zero-order-hold discretisation.
std::vector<double> step_response(const StateSpace& c, double dt, double t_end);

}  // namespace flight::control
