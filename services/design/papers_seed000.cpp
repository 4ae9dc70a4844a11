#include "papers_seed000.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include "flight/control/identified_speed_loop.hpp"
#include "flight/control/step_metrics.hpp"
#include "flight/control/ziegler_nichols.hpp"

namespace flight::design {

using control::TransferFunction;
using control::poly_mul;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Tables I-II as printed (12 rows each: two per experiment).
const double kTableIKa[] = {22.75, 18.00, 13.05, 17.61, 17.53, 18.29, 15.48, 15.48, 25.58, 16.49, 13.71, 32.30};
const double kTableIIKs[] = {19.61, 11.33, 6.81, 6.66, 6.13, 15.50, 15.50, 7.47, 13.63, 13.07, 11.45, 12.72};
const double kTableIITaus[] = {2.69, 1.37, 0.91, 0.81, 0.63, 2.12, 1.92, 0.77, 1.84, 2.17, 1.26, 2.15};
const double kTableIIL[] = {0.47, 0.59, 0.79, 0.81, 0.84, 0.57, 0.58, 0.81, 0.65, 0.83, 0.72, 0.70};

template <size_t N>
double mean(const double (&v)[N]) {
  return std::accumulate(v, v + N, 0.0) / static_cast<double>(N);
}

// Kp (Td s^2 + s + 1/Ti) / s.
TransferFunction pid(double kp, double ti, double td) { return {{kp * td, kp, kp / ti}, {1.0, 0.0}}; }

TransferFunction series(const TransferFunction& a, const TransferFunction& b) {
  return {poly_mul(a.num, b.num), poly_mul(a.den, b.den)};
}

}  // namespace

Seed000Loops seed000_loops(double krp, double kap) {
  // R_C = k / (s^2 + 1000 s + k), k = 19000 Krp; A_C = Kap k / (s (s^2 + 1000 s + k) + Kap k)
  // (lib/control/identified_speed_loop.hpp, with Tables I-II's C(s) and STF(s)).
  control::IdentifiedSpeedLoop id;
  id.krp = krp;
  id.kap = kap;
  Seed000Loops l;
  l.attitude_closed = control::attitude_closed_loop(id);
  l.speed_plant = control::speed_plant(id);
  l.delay_s = id.stf_delay_s;
  return l;
}

std::vector<double> seed000_speed_step(double kp, double ti, double td, double dt, double t_end) {
  const Seed000Loops l = seed000_loops();
  return control::step_response(control::delayed_unity_feedback(series(pid(kp, ti, td), l.speed_plant), l.delay_s), dt,
                                t_end);
}

std::vector<double> seed000_position_step(double kps, double tis, double tds, double kpp, double tip, double tdp, double dt,
                                          double t_end) {
  // Speed loop forward G = S A_C STF (delay apart), position controller P. With v the speed and
  // p its integral, v(t) = z(t - L), z = G (P (r - p) - v): x1 realises G P (input r - p), x2
  // realises G (input v), z = C1 x1 - C2 x2. Both are strictly proper, so the derivative kicks of
  // both PIDs on a step are handled exactly inside the realisations.
  const Seed000Loops l = seed000_loops();
  const TransferFunction g = series(pid(kps, tis, tds), l.speed_plant);
  const control::StateSpace h1 = control::realise(series(g, pid(kpp, tip, tdp))), h2 = control::realise(g);
  if (h1.D(0, 0) != 0.0 || h2.D(0, 0) != 0.0) throw std::logic_error("seed000: speed loop not strictly proper");
  const Eigen::Index n1 = h1.A.rows(), n2 = h2.A.rows(), n = n1 + n2 + 1;
  control::DelaySystem s;
  s.A = Eigen::MatrixXd::Zero(n, n);
  s.Ad = Eigen::MatrixXd::Zero(n, n);
  s.B = Eigen::MatrixXd::Zero(n, 1);
  s.Bd = Eigen::MatrixXd::Zero(n, 1);
  s.C = Eigen::MatrixXd::Zero(1, n);
  s.A.topLeftCorner(n1, n1) = h1.A;
  s.A.block(0, n - 1, n1, 1) = -h1.B;  // input r - p
  s.B.topRows(n1) = h1.B;
  s.A.block(n1, n1, n2, n2) = h2.A;
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(1, n);  // z = C1 x1 - C2 x2
  z.leftCols(n1) = h1.C;
  z.block(0, n1, 1, n2) = -h2.C;
  s.Ad.block(n1, 0, n2, n) = h2.B * z;  // x2 driven by v = z(t - L)
  s.Ad.bottomRows(1) = z;              // p' = v
  s.C(0, n - 1) = 1.0;
  s.delay_s = l.delay_s;
  return control::step_response(s, dt, t_end);
}

std::vector<PaperRow> seed000_rows() {
  std::vector<PaperRow> rows;
  const control::ZnGains zn = control::ziegler_nichols(0.4, 2.5);
  const std::string zn_note = "Ziegler-Nichols PID from the paper's Kcr 0.4, Tcr 2.5: 0.6 Kcr, Tcr/2, Tcr/8; the paper "
                              "prints Tds 0.31 for 0.3125";
  rows.push_back({"zn.kp", {0.24}, {zn.kp}, zn_note});
  rows.push_back({"zn.ti", {1.25}, {zn.ti_s}, zn_note});
  rows.push_back({"zn.td", {0.31}, {zn.td_s}, zn_note});

  char note[600];
  std::snprintf(note, sizeof note,
                "mean of the 12 K_a rows of Table I (the text says six experiments; each prints two rows): %.4f, "
                "printed as 19 in (12); tau_m is 0.001 in every row",
                mean(kTableIKa));
  rows.push_back({"table1.ka_mean", {19.0}, {mean(kTableIKa)}, note});
  std::snprintf(note, sizeof note,
                "means of the 12 rows of Table II: K_s %.4f, tau_s %.4f, L %.4f; the printed 11.7, 1.6, 0.7 of (14) "
                "are these rounded (tau_s 1.553 to one decimal), so the rows and the means agree",
                mean(kTableIIKs), mean(kTableIITaus), mean(kTableIIL));
  rows.push_back({"table2.ks_mean", {11.7}, {mean(kTableIIKs)}, note});
  rows.push_back({"table2.taus_mean", {1.6}, {mean(kTableIITaus)}, note});
  rows.push_back({"table2.l_mean", {0.7}, {mean(kTableIIL)}, note});

  const Seed000Loops l = seed000_loops();
  const control::UltimatePoint u = control::ultimate_gain(l.speed_plant, l.delay_s);
  const TransferFunction stf0{{11.7}, {1.6, 1.0}};
  const control::UltimatePoint no_att = control::ultimate_gain(stf0, l.delay_s);
  // First-order Pade of the delay, (1 - 0.35 s)/(1 + 0.35 s).
  const control::UltimatePoint pade1 = control::ultimate_gain(series(l.speed_plant, {{-0.35, 1.0}, {0.35, 1.0}}), 0.0);
  std::snprintf(note, sizeof note,
                "P controller around A_C STF with the exact 0.7 s delay (A_C from eq. 16 with Krp 10, Kap 12, its R_C "
                "read as the closed rate loop 19000 Krp/(s^2 + 1000 s + 19000 Krp): the printed one is 0 at DC): "
                "Kcr %.3f, Tcr %.2f s, not the paper's 0.4 and 2.5. No single reading gives both: without the "
                "attitude loop (STF alone) %.3f and %.2f s; with a first-order Pade delay %.3f (the paper's 0.4) "
                "but %.2f s; the unit and gain readings only scale Kcr (attitude in degrees: %.1f; C(s) once more in "
                "series: %.4f) and leave Tcr at %.2f s",
                u.gain, u.period_s, no_att.gain, no_att.period_s, pade1.gain, pade1.period_s, u.gain * 180.0 / std::numbers::pi,
                u.gain / 19.0, u.period_s);
  rows.push_back({"speed_loop.ultimate_gain", {0.4}, {u.found ? u.gain : kNaN}, note});
  rows.push_back({"speed_loop.ultimate_period_s", {2.5}, {u.found ? u.period_s : kNaN}, note});

  const double dt = 1e-3;
  auto add_step = [&](const std::string& prefix, const std::vector<double>& y, const std::string& what) {
    const control::StepMetrics m = control::step_metrics_about(y, dt, 1.0);
    const std::string n = what + "; exact delay (trapezoid on the delayed state, 1 ms steps); overshoot against the "
                                 "final value 1, rise 10-90 %, settling to 2 %; the paper prints no step figures "
                                 "(Fig. 5 compares a flown track with its simulation)";
    rows.push_back({prefix + ".overshoot_pct", {}, {m.overshoot_pct}, n});
    rows.push_back({prefix + ".rise_s", {}, {m.rise_s}, n});
    rows.push_back({prefix + ".settling_s", {}, {m.settled ? m.settling_s : kNaN}, n});
  };
  add_step("speed_loop.step", seed000_speed_step(0.24, 1.25, 0.31, dt, 60.0),
           "the Z-N PID of eq. 15 as printed (Kps 0.24, Tis 1.25, Tds 0.31, ideal derivative) on A_C STF");
  add_step("position_loop.step", seed000_position_step(0.24, 1.25, 0.31, 0.7, 2.3, 0.28, dt, 60.0),
           "Kpp 0.7, Tip 2.3, Tdp 0.28 (eq. 15) around the closed speed loop and an integrator (eq. 16's P_C)");
  return rows;
}

}  // namespace flight::design
