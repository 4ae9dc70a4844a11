#include "papers_seed001_004.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "flight/control/hover_lqr.hpp"
#include "flight/control/mjls.hpp"
#include "flight/link/link_model.hpp"
#include "flight/model/vehicle_model.hpp"

namespace flight::design {

using control::AttitudeObserverDesign;
using Eigen::MatrixXd;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const control::Poles kPoles = {-6.0, -6.2, -6.4, -6.6, -6.8, -7.0, -7.2, -7.4, -7.6};
const control::Poles kObserver = {-20.0, -25.0, -30.0};
constexpr double kPeriod_s = 0.035;

double abscissa(const MatrixXd& a) { return Eigen::EigenSolver<MatrixXd>(a, false).eigenvalues().real().maxCoeff(); }

// Pade [n/n] of exp(-p) in the normalised variable p = s tau, as a state-space (Ap, bp, cp, dp):
// exp(-s tau) is then (Ap / tau, bp / tau, cp, dp), with no tau^n in any coefficient.
struct Pade {
  MatrixXd A;
  Eigen::VectorXd b, c;
  double d = 0.0;
};
Pade pade(int n) {
  std::vector<double> ck(static_cast<size_t>(n) + 1);
  for (int k = 0; k <= n; ++k) {
    // c_k = (2n - k)! n! / ((2n)! k! (n - k)!), by lgamma to stay exact enough for n <= 10.
    ck[static_cast<size_t>(k)] = std::exp(std::lgamma(2 * n - k + 1) + std::lgamma(n + 1) - std::lgamma(2 * n + 1) -
                                          std::lgamma(k + 1) - std::lgamma(n - k + 1));
  }
  // D(p) = sum c_k p^k, N(p) = sum c_k (-p)^k; monic D: divide by c_n.
  const double cn = ck[static_cast<size_t>(n)];
  Pade p;
  p.A = MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) p.A(i, i + 1) = 1.0;
  for (int k = 0; k < n; ++k) p.A(n - 1, k) = -ck[static_cast<size_t>(k)] / cn;
  p.b = Eigen::VectorXd::Zero(n);
  p.b(n - 1) = 1.0;
  p.d = (n % 2 ? -1.0 : 1.0);  // N_n / D_n
  p.c = Eigen::VectorXd(n);
  for (int k = 0; k < n; ++k) p.c(k) = ((k % 2 ? -1.0 : 1.0) * ck[static_cast<size_t>(k)] - p.d * ck[static_cast<size_t>(k)]) / cn;
  return p;
}

// The continuous closed loop with delay tau on every torque channel.
MatrixXd continuous_loop(const AttitudeObserverDesign& d, double tau, const Pade& pd) {
  const auto& A = d.plant.A;
  const auto& B = d.plant.B;
  const auto& C = d.plant.C;
  const MatrixXd K1 = d.K.leftCols(3), K2 = d.K.middleCols(3, 3), Ki = d.K.rightCols(3);
  const auto& o = d.observer;
  // u = Mx x + Mz z + Mi xi (rates estimated as z + L y).
  const MatrixXd Mx = -(K1 + K2 * o.L) * C, Mz = -K2, Mi = -Ki;
  const int n = static_cast<int>(pd.A.rows()), nd = 3 * n;
  // State [x (6), xi (3), z (3), pade (3 n)].
  const int N = 12 + nd;
  MatrixXd M = MatrixXd::Zero(N, N);
  // Delayed torques: ud = Cd w + dp u, w' = Ad w + Bd u per channel.
  MatrixXd Ad = MatrixXd::Zero(nd, nd), Bd = MatrixXd::Zero(nd, 3), Cd = MatrixXd::Zero(3, nd);
  for (int ch = 0; ch < 3; ++ch) {
    Ad.block(ch * n, ch * n, n, n) = pd.A / tau;
    Bd.block(ch * n, ch, n, 1) = pd.b / tau;
    Cd.block(ch, ch * n, 1, n) = pd.c.transpose();
  }
  MatrixXd U = MatrixXd::Zero(3, N);  // u as a function of the state
  U.block(0, 0, 3, 6) = Mx;
  U.block(0, 6, 3, 3) = Mi;
  U.block(0, 9, 3, 3) = Mz;
  MatrixXd Ud = pd.d * U;  // delayed u
  Ud.block(0, 12, 3, nd) += Cd;
  M.block(0, 0, 6, N) = B * Ud;
  M.block(0, 0, 6, 6) += A;
  M.block(6, 0, 3, 6) = C;                       // xi' = y
  M.block(9, 0, 3, N) = o.Gu * U;                // the observer hears the undelayed torques
  M.block(9, 0, 3, 6) += o.Gy * C;
  M.block(9, 9, 3, 3) += o.F;
  M.block(12, 0, nd, N) = Bd * U;
  M.block(12, 12, nd, nd) += Ad;
  return M;
}

}  // namespace

double seed001_continuous_delay_margin_s(const AttitudeObserverDesign& d) {
  const Pade pd = pade(8);
  auto stable = [&](double tau) { return abscissa(continuous_loop(d, tau, pd)) < 0.0; };
  double lo = 1e-4;
  if (!stable(lo)) return 0.0;
  double hi = lo;
  while (stable(hi)) {
    lo = hi;
    hi *= 1.2;
    if (hi > 10.0) return kNaN;
  }
  for (int i = 0; i < 50; ++i) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return lo;
}

double seed001_discrete_spectral_radius(const AttitudeObserverDesign& d, double T, int extra) {
  const control::StateSpace p = control::c2d_zoh(d.plant, T);
  const MatrixXd K1 = d.K.leftCols(3), K2 = d.K.middleCols(3, 3), Ki = d.K.rightCols(3);
  const control::StateSpace& o = d.observer_discrete;
  const MatrixXd Dy = o.D.leftCols(3), Du = o.D.rightCols(3), By = o.B.leftCols(3), Bu = o.B.rightCols(3);
  // The plugin solves the algebraic loop through the observer's feed-through: u = M (...).
  const MatrixXd Minv = (MatrixXd::Identity(3, 3) + K2 * Du).inverse();
  const MatrixXd& C = d.plant.C;
  // Tustin integral written with s = xi_{k-1} + T/2 e_{k-1}: xi_k = s + T/2 y_k, s+ = s + T y_k.
  const MatrixXd Ky = Minv * (-(K1 + K2 * Dy) - Ki * (T / 2)), Kz = Minv * (-K2 * o.C), Ks = Minv * (-Ki);
  // State [x (6), zeta (3), s (3), q_1..q_extra (3 each)]: q_1 = u_{k-1}, ..., applied = q_extra.
  const int N = 12 + 3 * extra;
  MatrixXd U = MatrixXd::Zero(3, N);
  U.block(0, 0, 3, 6) = Ky * C;
  U.block(0, 6, 3, 3) = Kz;
  U.block(0, 9, 3, 3) = Ks;
  MatrixXd applied = U;
  if (extra > 0) {
    applied = MatrixXd::Zero(3, N);
    applied.block(0, 12 + 3 * (extra - 1), 3, 3) = MatrixXd::Identity(3, 3);
  }
  MatrixXd M = MatrixXd::Zero(N, N);
  M.block(0, 0, 6, N) = p.B * applied;
  M.block(0, 0, 6, 6) += p.A;
  M.block(6, 0, 3, N) = Bu * U;
  M.block(6, 0, 3, 6) += By * C;
  M.block(6, 6, 3, 3) += o.A;
  M.block(9, 0, 3, 6) = T * C;
  M.block(9, 9, 3, 3) += MatrixXd::Identity(3, 3);
  for (int k = 0; k < extra; ++k) {
    if (k == 0) M.block(12, 0, 3, N) = U;
    else M.block(12 + 3 * k, 12 + 3 * (k - 1), 3, 3) = MatrixXd::Identity(3, 3);
  }
  return control::spectral_radius(M);
}

std::vector<PaperRow> seed001_rows(const std::string& model_file) {
  std::vector<PaperRow> rows;
  model::VehicleModel m;
  if (!model::load_vehicle_model(model_file, m).empty()) return rows;
  const AttitudeObserverDesign d = control::design_attitude_observer(m.inertia_kgm2, kPoles, kObserver, kPeriod_s);
  rows.push_back({"hover_speed_rad_s", {429.0}, {m.hover_rotor_speed()},
                  "eq. 9 with Table I (deploy/models/quadrotor.yaml): sqrt(m g / (4 k)); the paper rounds 428.7"});
  auto sorted_real = [](const Eigen::VectorXcd& v) {
    std::vector<double> r;
    for (Eigen::Index i = 0; i < v.size(); ++i) r.push_back(v[i].real());
    std::sort(r.begin(), r.end());
    return r;
  };
  std::vector<double> paper_poles;
  for (const auto& p : kPoles) paper_poles.push_back(p.real());
  std::sort(paper_poles.begin(), paper_poles.end());
  rows.push_back({"attitude.closed_loop_poles", paper_poles, sorted_real(d.closed_loop_poles),
                  "eig(A_e - B_e K) of eq. 18-20, placed on body torques (B has rank 3 with four motors) and mixed"});
  std::vector<double> paper_obs;
  for (const auto& p : kObserver) paper_obs.push_back(p.real());
  std::sort(paper_obs.begin(), paper_obs.end());
  rows.push_back({"observer.poles", paper_obs, sorted_real(d.observer_poles),
                  "eig(A22 + L_obs A12) of eq. 21; our gain L = -L_obs"});
  const double dm = seed001_continuous_delay_margin_s(d);
  rows.push_back({"attitude.delay_margin_s", {}, {dm},
                  "not printed; the paper flies over a network with a 30 ms mean (exponential) delay. Ours: the "
                  "smallest delay on all three torque channels at once that makes the continuous loop (with the "
                  "observer) unstable, by bisection on an order-8 Pade model"});
  int extra = 0;
  while (extra < 40 && seed001_discrete_spectral_radius(d, kPeriod_s, extra + 1) < 1.0) ++extra;
  rows.push_back({"discrete_35ms.max_extra_delay_s", {}, {extra * kPeriod_s},
                  "not printed. Ours: the most whole 35 ms periods between the computed and the applied torques "
                  "with the discrete loop (ZOH plant, Tustin integrators and observer) still stable; " +
                      std::to_string(extra) + " period(s)"});
  rows.push_back({"discrete_35ms.spectral_radius", {}, {seed001_discrete_spectral_radius(d, kPeriod_s, 0)},
                  "the discrete loop's slowest pole; the continuous -6.0 maps to exp(-6.0 * 0.035) = 0.81"});
  return rows;
}

double seed004_loss_threshold(const std::string& model_file, double period_s) {
  model::VehicleModel m;
  if (!model::load_vehicle_model(model_file, m).empty()) return kNaN;
  const control::HoverLqr d = control::design_hover_lqr({m.mass_kg, m.gravity_mps2, m.inertia_kgm2}, m.allocation(),
                                                        period_s, control::HoverLqrSettings{}, m.hover_rotor_speed(),
                                                        m.rotor_speed_max_radps);
  return control::hold_loss_threshold(control::hold_last_value_modes(d.discrete.A, d.discrete.B, d.K), 1e-3);
}

std::vector<PaperRow> seed004_rows(const std::string& model_file) {
  std::vector<PaperRow> rows;
  link::LinkConfig::Range r;  // eq. 15's numbers: a = 4, 18 dBm, -100 dBm
  rows.push_back({"path_loss.max_range_m", {890.0}, {link::LinkModel::max_range_m(r)},
                  "eq. 15, P_r = P_s / d^a: 10^((18 + 100) / 40) = 891 m; the paper reads about 890 m off its plot"});
  // The paper prints no loop period (TrueTime simulation); ours at flightd's default 500 Hz, and
  // the same computation at slower rates for the note.
  const double p500 = seed004_loss_threshold(model_file, 0.002);
  const double p100 = seed004_loss_threshold(model_file, 0.01), p50 = seed004_loss_threshold(model_file, 0.02);
  const double p28 = seed004_loss_threshold(model_file, 0.035);
  char note[1200];
  std::snprintf(note, sizeof note,
                "computed: the paper's discrete LQR (12-state hover linearisation, ZOH, Bryson weights as in the lqr "
                "plugin, deploy/models/quadrotor.yaml) with each sample's command lost independently with "
                "probability p and the last one held (the same as losing the state it is computed from), as a Markov "
                "jump linear system; the threshold is where the second-moment operator's spectral radius crosses 1 "
                "(bisection). The paper prints no loop period; at flightd's 500 Hz it is %.3f; at 100 Hz %.3f, 50 Hz "
                "%.3f, 35 ms %.3f, against the paper's about 0.5 (stable at 40 %%, unstable between 50 and 60 %%). "
                "Measured: bench/net/loss_sweep.sh flies LQR in lockstep (500 Hz loop, 100 Hz poses, Bernoulli loss "
                "on the poses only) and ends in the failsafe from about 85 %% loss, because the 500 Hz IMU carries "
                "the estimate between poses; the paper loses the whole state at the control rate and holds the last "
                "value",
                p500, p100, p50, p28);
  rows.push_back({"packet_loss.threshold", {0.5}, {p500}, note});
  return rows;
}

}  // namespace flight::design
