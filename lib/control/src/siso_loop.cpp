#include "flight/control/siso_loop.hpp"

#include <cmath>
#include <stdexcept>

#include "flight/control/step_metrics.hpp"

namespace flight::control {

std::complex<double> evaluate(const std::vector<double>& poly, std::complex<double> s) {
  std::complex<double> v = 0.0;
  for (double c : poly) v = v * s + c;
  return v;
}

std::complex<double> evaluate(const TransferFunction& tf, std::complex<double> s) {
  return evaluate(tf.num, s) / evaluate(tf.den, s);
}

double mixed_sensitivity_norm(const TransferFunction& g, const TransferFunction& k, const TransferFunction& f,
                              const TransferFunction& w1, const TransferFunction& w2, const TransferFunction& w3,
                              double w_min, double w_max, int points, double* at_rad_s) {
  if (!(w_min > 0.0) || !(w_max > w_min) || points < 2) throw std::invalid_argument("mixed_sensitivity_norm: grid");
  double best = 0.0;
  for (int i = 0; i < points; ++i) {
    const double w = w_min * std::pow(w_max / w_min, static_cast<double>(i) / (points - 1));
    const std::complex<double> s(0.0, w);
    const std::complex<double> gk = evaluate(g, s) * evaluate(k, s);
    const std::complex<double> sens = 1.0 / (1.0 + gk * evaluate(f, s));
    // A column of three SISO functions: its largest singular value is its Euclidean norm.
    const double n = std::sqrt(std::norm(evaluate(w1, s) * sens) + std::norm(evaluate(w2, s) * evaluate(k, s) * sens) +
                               std::norm(evaluate(w3, s) * gk * sens));
    if (n > best) {
      best = n;
      if (at_rad_s) *at_rad_s = w;
    }
  }
  return best;
}

std::vector<double> poly_mul(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || b.empty()) return {};
  std::vector<double> c(a.size() + b.size() - 1, 0.0);
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

TransferFunction lpf_pid_tf(double kp, double ki, double kd, double n) {
  // Over the common denominator s (N s + 1):
  //   Kp s (N s + 1) + Ki (N s + 1) + Kd s^2 = (Kp N + Kd) s^2 + (Kp + Ki N) s + Ki.
  return {{kp * n + kd, kp + ki * n, ki}, {n, 1.0, 0.0}};
}

TransferFunction lowpass_tf(double tf_s) {
  if (tf_s == 0.0) return {{1.0}, {1.0}};
  return {{1.0}, {tf_s, 1.0}};
}

StateSpace realise(const TransferFunction& tf) {
  std::vector<double> den = tf.den, num = tf.num;
  while (den.size() > 1 && den.front() == 0.0) den.erase(den.begin());
  while (num.size() > 1 && num.front() == 0.0) num.erase(num.begin());
  if (den.empty() || den.front() == 0.0) throw std::invalid_argument("realise: zero denominator");
  if (num.size() > den.size()) throw std::invalid_argument("realise: improper transfer function");
  const auto n = static_cast<Eigen::Index>(den.size() - 1);
  const double a0 = den.front();
  std::vector<double> b(den.size(), 0.0);  // numerator padded to the denominator's length
  for (size_t i = 0; i < num.size(); ++i) b[den.size() - num.size() + i] = num[i] / a0;
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(n, n);
  s.B = Eigen::MatrixXd::Zero(n, 1);
  s.C = Eigen::MatrixXd::Zero(1, n);
  s.D = Eigen::MatrixXd::Constant(1, 1, b[0]);
  if (n == 0) return s;
  // x1' = x2, ..., xn' = -a_n x1 - ... - a_1 xn + u; y = sum (b_i - b_0 a_i) x_{n+1-i} + b_0 u.
  for (Eigen::Index i = 0; i + 1 < n; ++i) s.A(i, i + 1) = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ai = den[static_cast<size_t>(n - i)] / a0;  // coefficient of s^i
    s.A(n - 1, i) = -ai;
    s.C(0, i) = b[static_cast<size_t>(n - i)] - b[0] * ai;
  }
  s.B(n - 1, 0) = 1.0;
  return s;
}

StateSpace closed_loop(const TransferFunction& g, const TransferFunction& k, const TransferFunction& f) {
  const StateSpace G = realise(g), K = realise(k), F = realise(f);
  if (std::abs(G.D(0, 0)) > 0.0) throw std::invalid_argument("closed_loop: the plant must be strictly proper");
  const Eigen::Index ng = G.A.rows(), nk = K.A.rows(), nf = F.A.rows(), n = ng + nk + nf;
  // y = Cg xg;  yf = Cf xf + Df y;  e = r - yf;  u = Ck xk + Dk e.
  const double dk = K.D(0, 0), df = F.D(0, 0);
  StateSpace c;
  c.A = Eigen::MatrixXd::Zero(n, n);
  c.B = Eigen::MatrixXd::Zero(n, 1);
  c.C = Eigen::MatrixXd::Zero(1, n);
  c.D = Eigen::MatrixXd::Zero(1, 1);
  // e as a row over the state, plus r.
  Eigen::RowVectorXd e_x = Eigen::RowVectorXd::Zero(n);
  e_x.segment(ng + nk, nf) = -F.C.row(0);
  e_x.segment(0, ng) -= df * G.C.row(0);
  Eigen::RowVectorXd u_x = dk * e_x;
  u_x.segment(ng, nk) += K.C.row(0);
  c.A.block(0, 0, ng, n) = G.B * u_x;
  c.A.block(0, 0, ng, ng) += G.A;
  c.B.block(0, 0, ng, 1) = G.B * dk;
  c.A.block(ng, 0, nk, n) = K.B * e_x;
  c.A.block(ng, ng, nk, nk) += K.A;
  c.B.block(ng, 0, nk, 1) = K.B;
  c.A.block(ng + nk, 0, nf, ng) = F.B * G.C;
  c.A.block(ng + nk, ng + nk, nf, nf) += F.A;
  c.C.block(0, 0, 1, ng) = G.C;
  return c;
}

std::vector<double> step_response(const StateSpace& c, double dt, double t_end) {
  const StateSpace d = c2d_zoh(c, dt);
  return discrete_step(d, static_cast<int>(std::lround(t_end / dt)) + 1);
}

}  // namespace flight::control
