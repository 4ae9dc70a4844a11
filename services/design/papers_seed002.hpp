#pragma once
// Seed 002's printed numbers (Mohammed, Mary) next to ours, for `flight-design papers` and the
// papers tests: the linearisation of Table I at the pitch-zero trim, the decoupled plants it
// gives, and the step responses of the three controllers of Tables II-III on the paper's own
// decoupled models (17)-(18), with the interpretation each number needed.
#include <string>
#include <vector>

#include "flight/control/siso_loop.hpp"
#include "flight/control/step_metrics.hpp"
#include "lpf_pid_hinf.hpp"

namespace flight::design {

struct PaperRow {
  std::string key;                 // e.g. "proposed.pitch.step.rise_s"
  std::vector<double> paper;       // empty: the paper prints no number (symbols only)
  std::vector<double> ours;        // one value, or a row-major matrix; NaN: not defined
  std::string note;
};

// The paper's decoupled models (17), (18): pitch and yaw angle per volt.
control::TransferFunction seed002_pitch_model();
control::TransferFunction seed002_yaw_model();

// Which controller of Tables II-III, and how the optimal PID's printed N is read.
enum class Seed002Controller { proposed, optimal_pid, optimal_pid_n_as_time_constant, hinf };

// The standard H-infinity controllers as printed (section VI), pitch or yaw.
control::TransferFunction seed002_hinf(bool pitch);

// Closed-loop unit-step response r -> y (eq. 23) of one axis ("pitch" or "yaw") with one
// controller, sampled every dt for t_end seconds.
std::vector<double> seed002_step(Seed002Controller c, bool pitch, double dt, double t_end);

// gamma of eq. 24 with the paper's weights (25)-(27) for one controller and axis.
double seed002_gamma(Seed002Controller c, bool pitch, double* at_rad_s = nullptr);

// The weights (25)-(27).
Weights seed002_weights();
// Our fixed-structure H-infinity tuning of the LPF-PID on (17) / (18) with those weights, from a
// stated start (pitch: a stable low-gain PID, since the printed gains end in a poor local
// minimum; yaw: the printed gains).
HinfTuning seed002_tuned(bool pitch);

std::vector<PaperRow> seed002_rows();

}  // namespace flight::design
