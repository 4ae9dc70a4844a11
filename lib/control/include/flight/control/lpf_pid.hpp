#pragma once
// The LPF-PID of seed 002 (Mohammed, Mary), one axis, discretised by Tustin at a fixed period.
//
//   K(s) = Kp + Ki/s + Kd s/(N s + 1)        (eq. 19, read as printed in the paper's text: the
//                                             printed formula repeats Kd where Ki/s belongs)
//   F(s) = 1/(Tf s + 1)                       (eq. 20) on the measurement: the loop is
//   u = K (r - F y), so that S = (1 + G K F)^-1 as in eq. 21.
//
// N is the derivative filter's time constant in seconds (the paper calls it a "time constant
// parameter", and its proposed N = 209e-6 only makes sense as one). Tustin is used for all three
// dynamic parts because it keeps the continuous design's frequency response up to the warping
// near Nyquist; note that it maps a time constant shorter than half the period onto a negative
// real pole (a filter that alternates sign each sample): keep N and Tf above T/2 where that
// matters.
//
// The derivative acts on b r - F y (b = derivative_weight): b = 1 is the paper's error form,
// b = 0 differentiates the filtered measurement only, so that a reference step gives no
// derivative kick. The integral is clamped and is held while the output is saturated in the
// direction the error pushes (conditional integration), so it does not wind up.
//
// No allocation; update() and preset() are real-time safe.
#include <limits>

namespace flight::control {

struct LpfPidGains {
  double kp = 0.0;
  double ki = 0.0;      // 1/s times the output per unit error
  double kd = 0.0;      // s times the output per unit error
  double n_s = 0.0;     // derivative filter time constant N; must be > 0 when kd != 0
  double tf_s = 0.0;    // measurement low-pass time constant Tf; 0: no filter
  double derivative_weight = 1.0;  // b in d/dt (b r - F y)
  double integral_limit = std::numeric_limits<double>::infinity();  // bound on the integral term
  double output_limit = std::numeric_limits<double>::infinity();
};

// Checks a set of gains; returns an empty string or what is wrong.
const char* lpf_pid_gains_problem(const LpfPidGains& g);

class LpfPid {
 public:
  LpfPid() = default;
  // Throws std::invalid_argument on gains lpf_pid_gains_problem rejects or a period <= 0.
  LpfPid(const LpfPidGains& g, double period_s);

  // One sample: reference r and raw measurement y. The first call after construction or reset()
  // starts the filters at y (no start-up transient).
  double update(double r, double y);

  // Bumpless transfer: sets the filters to the steady state of a measurement moving at dy_dt
  // (the reference taken as still) and the integral so that update(r, y) returns `output`.
  // Exact unless the integral limit cuts it.
  void preset(double output, double r, double y, double dy_dt);

  // Moves the integral term by `delta`, so that the next output moves by the same amount (a
  // caller that knows the output it must continue uses this after a trial update).
  void shift_integral(double delta);

  void reset() { primed_ = false; }

  [[nodiscard]] double filtered() const { return yf_; }
  [[nodiscard]] double integral() const { return integ_; }
  [[nodiscard]] const LpfPidGains& gains() const { return g_; }
  [[nodiscard]] double period() const { return t_; }
  // Tustin coefficients: yf+ = af yf + bf (y + y_prev), d+ = ad d + bd (s - s_prev).
  [[nodiscard]] double filter_pole() const { return af_; }
  [[nodiscard]] double derivative_pole() const { return ad_; }

 private:
  void prime(double r, double y);

  LpfPidGains g_;
  double t_ = 1.0;
  double af_ = 0.0, bf_ = 0.5, ad_ = 0.0, bd_ = 0.0;
  bool primed_ = false;
  double yf_ = 0.0, y_prev_ = 0.0, e_prev_ = 0.0, s_prev_ = 0.0, d_ = 0.0, integ_ = 0.0;
};

}  // namespace flight::control
