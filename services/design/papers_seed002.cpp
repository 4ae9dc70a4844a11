#include "papers_seed002.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "flight/control/heli2dof_lpf_pid.hpp"
#include "flight/model/heli2dof.hpp"

namespace flight::design {

using control::TransferFunction;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The standard H-infinity controllers as printed (section VI).
TransferFunction hinf_pitch() {
  const auto num = control::poly_mul(control::poly_mul({3.59e6, 0.0}, {1.0, 42.31}), {1.0, 29.52, 21.0});
  const auto den = control::poly_mul(control::poly_mul(control::poly_mul({1.0, 14.76}, {1.0, 5.0}), {1.0, 5.0}),
                                     {1.0, 307.1, 4.304e4});
  return {num, den};
}
TransferFunction hinf_yaw() {
  const auto num = control::poly_mul(control::poly_mul({9.3287e5, 0.0}, {1.0, 42.81}), {1.0, 0.02206, 0.0001217});
  const auto den = control::poly_mul(control::poly_mul(control::poly_mul({1.0, 0.01103}, {1.0, 5.0}), {1.0, 5.0}),
                                     {1.0, 308.4, 4.304e4});
  return {num, den};
}

void add_step(std::vector<PaperRow>& rows, const std::string& prefix, const std::vector<double>& y, double dt,
              const double paper[3], const std::string& note) {
  const control::StepMetrics m = control::step_metrics(y, dt, 1.0);
  const bool usable = std::abs(m.final_value - 1.0) < 0.1;  // it follows the step at all
  rows.push_back({prefix + ".overshoot_pct", {paper[0]}, {usable ? m.overshoot_pct : kNaN}, note});
  rows.push_back({prefix + ".rise_s", {paper[1]}, {usable ? m.rise_s : kNaN}, note});
  rows.push_back({prefix + ".settling_s", {paper[2]}, {usable && m.settled ? m.settling_s : kNaN}, note});
}

}  // namespace

TransferFunction seed002_hinf(bool pitch) { return pitch ? hinf_pitch() : hinf_yaw(); }

TransferFunction seed002_pitch_model() { return {{0.924, 13.64}, {1.0, 29.52, 217.9, 0.0}}; }
TransferFunction seed002_yaw_model() { return {{3.677, 0.04055}, {1.0, 0.02206, 0.0001217, 0.0}}; }

namespace {

// The controller K and the measurement filter F of one row of Tables II-III.
std::pair<TransferFunction, TransferFunction> controller(Seed002Controller c, bool pitch) {
  TransferFunction k, f = control::lowpass_tf(0.0);
  switch (c) {
    case Seed002Controller::proposed:
      k = pitch ? control::lpf_pid_tf(1.26e3, 0.000126, 112.0, 209e-6) : control::lpf_pid_tf(0.00353, 0.000216, 27.3, 463e-7);
      f = control::lowpass_tf(pitch ? 0.2e-3 : 0.1e-3);
      break;
    case Seed002Controller::optimal_pid:  // N as MATLAB's filter coefficient: Kd s / (s / N + 1)
      k = pitch ? control::lpf_pid_tf(492.32, 1688.88, 25.02, 1.0 / 95.87)
                : control::lpf_pid_tf(6.9e-5, 1.7727e-7, 0.004699, 1.0 / 0.0716);
      break;
    case Seed002Controller::optimal_pid_n_as_time_constant:
      k = pitch ? control::lpf_pid_tf(492.32, 1688.88, 25.02, 95.87) : control::lpf_pid_tf(6.9e-5, 1.7727e-7, 0.004699, 0.0716);
      break;
    case Seed002Controller::hinf:
      k = pitch ? hinf_pitch() : hinf_yaw();
      break;
  }
  return {k, f};
}

}  // namespace

std::vector<double> seed002_step(Seed002Controller c, bool pitch, double dt, double t_end) {
  const auto [k, f] = controller(c, pitch);
  const TransferFunction g = pitch ? seed002_pitch_model() : seed002_yaw_model();
  return control::step_response(control::closed_loop(g, k, f), dt, t_end);
}

Weights seed002_weights() {
  // (25)-(27): W1 = (s + 6)^2 / ((s + 0.0006)(s + 0.6)), W2 = 0.0001, W3 = 2000 (s + 10)(s + 50) / (s + 1000)^2.
  return {{control::poly_mul({1.0, 6.0}, {1.0, 6.0}), control::poly_mul({1.0, 0.0006}, {1.0, 0.6})},
          {{0.0001}, {1.0}},
          {control::poly_mul({2000.0, 20000.0}, {1.0, 50.0}), control::poly_mul({1.0, 1000.0}, {1.0, 1000.0})}};
}

double seed002_gamma(Seed002Controller c, bool pitch, double* at_rad_s) {
  const auto [k, f] = controller(c, pitch);
  const Weights w = seed002_weights();
  return control::mixed_sensitivity_norm(pitch ? seed002_pitch_model() : seed002_yaw_model(), k, f, w.w1, w.w2, w.w3,
                                         1e-5, 1e5, 20001, at_rad_s);
}

HinfTuning seed002_tuned(bool pitch) {
  const LpfPidParams start = pitch ? LpfPidParams{20.0, 10.0, 1.0, 0.01, 0.001}
                                   : LpfPidParams{0.00353, 0.000216, 27.3, 463e-7, 1e-4};
  return tune_lpf_pid_hinf(pitch ? seed002_pitch_model() : seed002_yaw_model(), seed002_weights(), start);
}

std::vector<PaperRow> seed002_rows() {
  std::vector<PaperRow> rows;
  const model::Heli2DofModel m;  // Table I
  const model::Heli2DofLinear l = model::linearise_heli2dof(m, 0.0);
  const std::string lin = "Table I into (9)-(10): -B/(J + m l^2) and K/(J + m l^2); the paper prints the symbols only";
  rows.push_back({"linearised.a33", {}, {l.A(2, 2)}, lin});
  rows.push_back({"linearised.a44", {}, {l.A(3, 3)}, lin});
  rows.push_back({"linearised.b", {}, {l.B(2, 0), l.B(2, 1), l.B(3, 0), l.B(3, 1)}, lin + " (rows pitch'', yaw'')"});
  const Eigen::Matrix2d b = l.B.bottomRows<2>();
  const control::DecoupledPlants d = control::decoupled_plants(l.A(2, 2), l.A(3, 3), b, control::static_decoupler(b));
  const std::string dec =
      "g/(s(s - pole)) after the static decouplers G_p = -b32/b31, G_y = -b41/b42 (eq. 15-16); the paper's own "
      "decoupled models (17)-(18) are third order with zeros and do not follow from Table I";
  rows.push_back({"decoupled_from_table.pitch.gain", {}, {d.pitch.gain}, dec});
  rows.push_back({"decoupled_from_table.pitch.pole", {}, {d.pitch.pole}, dec});
  rows.push_back({"decoupled_from_table.yaw.gain", {}, {d.yaw.gain}, dec});
  rows.push_back({"decoupled_from_table.yaw.pole", {}, {d.yaw.pole}, dec});

  const double dt = 1e-5;
  const double p_prop[3] = {0.0, 0.0179, 0.0599}, y_prop[3] = {0.0, 0.0173, 0.0297};
  const double p_pid[3] = {10.1429, 0.0512, 0.5382}, y_pid[3] = {39.3804, 0.0124, 0.1230};
  const double p_hinf[3] = {43.5204, 0.0151, 0.0852}, y_hinf[3] = {44.6372, 0.0149, 0.0838};
  const std::string metrics = "; overshoot against the final value, rise 10-90 %, settling to 2 %";
  add_step(rows, "proposed.pitch.step", seed002_step(Seed002Controller::proposed, true, dt, 2.0), dt, p_prop,
           "printed gains and Tf on (17), N read as a time constant (209e-6 s)" + metrics +
               "; no overshoot as printed, but 25 % slower than printed (not explained by the printed numbers)");
  add_step(rows, "proposed.yaw.step", seed002_step(Seed002Controller::proposed, false, dt, 2.0), dt, y_prop,
           "printed gains and Tf on (18)" + metrics + "; no overshoot as printed, rise and settling about 25 % longer");
  add_step(rows, "optimal_pid.pitch.step", seed002_step(Seed002Controller::optimal_pid, true, dt, 3.0), dt, p_pid,
           "N = 95.87 read as MATLAB's filter coefficient, Kd s/(s/N + 1): reproduces Table II within 3 %; read as "
           "a time constant (as the proposed controller's N) it gives 52 % overshoot" + metrics);
  add_step(rows, "optimal_pid.yaw.step", seed002_step(Seed002Controller::optimal_pid, false, dt, 3.0), dt, y_pid,
           "the printed gains (Kp 6.9e-5, Ki 1.77e-7, Kd 4.7e-3) barely move model (18): at most 8 % of the step "
           "after 5 s under either reading of N, so no step figures exist; Table III cannot come from these gains");
  {
    // Long enough for its slow mode: the final value is the loop's DC gain.
    const std::vector<double> y = seed002_step(Seed002Controller::hinf, true, dt, 10.0);
    double peak = 0.0;
    for (double v : y) peak = std::max(peak, v);
    const control::StepMetrics hm = control::step_metrics(y, dt, 1.0);
    char note[400];
    std::snprintf(note, sizeof note,
                  "as printed; its zero at s = 0 cancels the plant's integrator, so the loop settles at %.3f, not 1: "
                  "against 1 the overshoot is %.1f %% (the paper's 43.5 %%), against the final value %.1f %%; "
                  "settling to 2 %% of the final value takes %.2f s, not 0.085 s",
                  hm.final_value, (peak - 1.0) * 100.0, hm.overshoot_pct, hm.settling_s);
    add_step(rows, "hinf.pitch.step", y, dt, p_hinf, note);
  }
  for (const bool pitch : {true, false}) {
    double at = 0.0;
    const double gamma = seed002_gamma(Seed002Controller::proposed, pitch, &at);
    char note[400];
    std::snprintf(note, sizeof note,
                  "eq. 24 claims gamma < 1 (the paper's value is that bound); with the printed weights (25)-(27), gains "
                  "and model the norm is %.1f, at %.0f rad/s, where W3 (2000 at high frequency) meets a loop whose "
                  "bandwidth is about 100 rad/s: the printed controller does not satisfy (24)",
                  gamma, at);
    rows.push_back({std::string("proposed.") + (pitch ? "pitch" : "yaw") + ".gamma", {1.0}, {gamma}, note});
  }
  for (const bool pitch : {true, false}) {
    const HinfTuning t = seed002_tuned(pitch);
    const auto& q = t.params;
    char note[500];
    std::snprintf(note, sizeof note,
                  "ours: Kp, Ki, Kd, N, Tf tuned for the smallest gamma of eq. 24 with the printed weights (L-BFGS on "
                  "a p-norm over frequency, closed loop kept stable) from gamma %.2f: Kp %.4g, Ki %.4g, Kd %.4g, "
                  "N %.4g s, Tf %.3g s; gamma stays above 1, so (24) cannot be met with this structure from here, "
                  "and the weights give the filter no work (Tf shrinks toward 0)",
                  t.gamma_start, q.kp, q.ki, q.kd, q.n_s, q.tf_s);
    rows.push_back({std::string("hinf_tuned.") + (pitch ? "pitch" : "yaw") + ".gamma", {1.0}, {t.gamma}, note});
  }
  add_step(rows, "hinf.yaw.step", seed002_step(Seed002Controller::hinf, false, dt, 2.0), dt, y_hinf,
           "as printed (final value 0.993)" + metrics + "; settling as printed, overshoot 4 points above it");
  return rows;
}

}  // namespace flight::design
