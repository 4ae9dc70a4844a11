#pragma once
// Seed 002's robustness study (section VI-B) on the nonlinear Table I helicopter rather than on
// the linear models: a step reference on pitch or on yaw, the pulse disturbance (amplitude 0.3,
// 0.1 s, read as a torque in N m on the stepped axis once the step has settled), white
// measurement noise on both angles, and +-20 % on every Table I parameter of the plant (seeded
// Monte Carlo; the controllers keep the nominal decoupler and trim). For the paper's three
// controllers (proposed LPF-PID, optimal PID, standard H-infinity, gains as printed) and ours
// (heli2dof_table1_*_gains), each with the static decoupler of eq. 15-16 and the trim fed forward.
//
// The paper's steps are unit steps on its linear models; 1 rad of pitch is beyond the stops
// (+-0.7 rad), so the pitch step is 0.2 rad, yaw keeps 1 rad, and the step IAE is per unit of
// step (IAE / step) so that it reads as the paper's unit-step IAE.
#include <string>
#include <vector>

#include "flight/model/heli2dof.hpp"

namespace flight::design {

enum class HeliController { proposed, optimal_pid, hinf, ours };
inline constexpr HeliController kHeliControllers[] = {HeliController::proposed, HeliController::optimal_pid,
                                                      HeliController::hinf, HeliController::ours};
const char* heli_controller_name(HeliController c);

struct RobustnessSettings {
  double period_s = 1e-4;        // controller and plant step (the proposed N, Tf are 0.05-0.2 ms)
  double pitch_step_rad = 0.2;
  double yaw_step_rad = 1.0;
  double pulse_start_s = 6.0, pulse_length_s = 0.1, pulse_nm = 0.3;
  double t_end_s = 12.0;
  double noise_rad = 0.5e-3;     // standard deviation per sample, on both measured angles
  double variation = 0.2;        // each Table I parameter uniform in (1 +- variation) nominal
  int samples = 30;              // Monte Carlo draws
  unsigned seed = 2;
  double band = 0.02;            // recovery: back inside +- band * step for good
};

struct AxisRun {
  std::vector<double> t_s, y;    // decimated trace (every 10 ms): the stepped angle / step
  double iae_step = 0.0;         // int |r - y| dt over [0, pulse) / step, s
  double iae_disturbance = 0.0;  // int |r - y| dt over [pulse, end), rad s
  double peak_deviation_rad = 0.0;  // largest |y - r| after the pulse starts
  double recovery_s = 0.0;       // from the pulse start until back inside the band; NaN: never
  double other_axis_rad = 0.0;   // largest |deviation| of the other (held) axis
  bool follows = false;          // finite, and mean |r - y| over the last second < 5 % of the step
  double max_command_v = 0.0;    // largest |command| before the amplifiers clip it
};

AxisRun fly_heli(HeliController c, bool pitch_axis, const model::Heli2DofModel& plant, const RobustnessSettings& s,
                 bool noise, unsigned noise_seed);

struct Spread {
  double min = 0.0, median = 0.0, max = 0.0;  // over the runs where it is defined
  int defined = 0;
};

struct RobustnessRow {
  HeliController controller;
  bool pitch_axis;
  AxisRun clean, noisy;          // nominal plant, without and with noise
  std::vector<AxisRun> varied;   // Monte Carlo, with noise (traces dropped)
  int follows = 0;               // of varied.size()
  Spread iae_step, iae_disturbance, recovery_s, peak_deviation_rad;
};

// The plants of the Monte Carlo (the same draws for every controller).
std::vector<model::Heli2DofModel> seed002_varied_plants(const RobustnessSettings& s);

std::vector<RobustnessRow> robustness_study(const RobustnessSettings& s);

// Terminal table, and an SVG: responses of the nominal noisy runs (pitch and yaw) and the step and
// disturbance IAE per controller with the Monte Carlo spread. Returns "" or what went wrong.
std::string robustness_table(const std::vector<RobustnessRow>& rows, const RobustnessSettings& s);
std::string write_robustness_plot(const std::string& path, const std::vector<RobustnessRow>& rows,
                                  const RobustnessSettings& s);

}  // namespace flight::design
