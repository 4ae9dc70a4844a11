#include "flight/control/delay_loop.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "flight/control/lti.hpp"

namespace flight::control {

namespace {

// Phase step from a to b (wrapped into (-pi, pi]).
double wrapped_step(double a, double b) {
  double d = b - a;
  while (d > std::numbers::pi) d -= 2.0 * std::numbers::pi;
  while (d <= -std::numbers::pi) d += 2.0 * std::numbers::pi;
  return d;
}

}  // namespace

UltimatePoint ultimate_gain(const TransferFunction& g, double delay_s, double w_min, double w_max) {
  if (!(w_min > 0.0) || !(w_max > w_min) || delay_s < 0.0) throw std::invalid_argument("ultimate_gain: band or delay");
  constexpr int kPoints = 200000;
  const double ratio = std::pow(w_max / w_min, 1.0 / kPoints);
  // Unwrapped phase of the rational part, the delay's -w L added exactly.
  double w = w_min, arg = std::arg(evaluate(g, {0.0, w})), unwrapped = arg;
  UltimatePoint p;
  for (int i = 1; i <= kPoints; ++i) {
    const double w2 = w * ratio, arg2 = std::arg(evaluate(g, {0.0, w2}));
    const double unwrapped2 = unwrapped + wrapped_step(arg, arg2);
    if (unwrapped2 - w2 * delay_s <= -std::numbers::pi && unwrapped - w * delay_s > -std::numbers::pi) {
      double lo = w, hi = w2;
      for (int k = 0; k < 80; ++k) {
        const double mid = std::sqrt(lo * hi);
        const double ph = unwrapped + wrapped_step(arg, std::arg(evaluate(g, {0.0, mid}))) - mid * delay_s;
        (ph > -std::numbers::pi ? lo : hi) = mid;
      }
      p.found = true;
      p.frequency_rad_s = 0.5 * (lo + hi);
      p.gain = 1.0 / std::abs(evaluate(g, {0.0, p.frequency_rad_s}));
      p.period_s = 2.0 * std::numbers::pi / p.frequency_rad_s;
      return p;
    }
    w = w2, arg = arg2, unwrapped = unwrapped2;
  }
  return p;
}

std::vector<double> step_response(const DelaySystem& s, double dt, double t_end) {
  const Eigen::Index n = s.A.rows();
  if (s.A.cols() != n || s.Ad.rows() != n || s.Ad.cols() != n || s.B.rows() != n || s.Bd.rows() != n ||
      s.C.cols() != n || s.B.cols() != 1 || s.Bd.cols() != 1 || s.C.rows() != 1)
    throw std::invalid_argument("step_response: DelaySystem dimensions");
  if (!(dt > 0.0) || !(t_end >= 0.0)) throw std::invalid_argument("step_response: dt, t_end");
  const double steps = s.delay_s / dt;
  const long d = std::lround(steps);
  if (d < 1 || std::abs(steps - static_cast<double>(d)) > 1e-6) throw std::invalid_argument("step_response: delay must be a whole number (>= 1) of dt");
  // Phi = e^(A dt), Gamma = int_0^dt e^(A tau) d tau (the ZOH of a unit input on every state).
  const StateSpace zoh = c2d_zoh({s.A, Eigen::MatrixXd::Identity(n, n), s.C, Eigen::MatrixXd::Zero(1, n)}, dt);
  const long samples = std::lround(t_end / dt) + 1;
  std::vector<Eigen::VectorXd> x(static_cast<size_t>(samples), Eigen::VectorXd::Zero(n));
  std::vector<double> y(static_cast<size_t>(samples), 0.0);
  auto past = [&](long k) -> Eigen::VectorXd { return k >= 0 ? x[static_cast<size_t>(k)] : Eigen::VectorXd::Zero(n); };
  for (long k = 0; k + 1 < samples; ++k) {
    // Over [k dt, (k + 1) dt): u = 1, u(t - L) = 1 once k >= d, x(t - L) between x[k - d] and x[k - d + 1].
    Eigen::VectorXd f = s.B + s.Ad * (0.5 * (past(k - d) + past(k - d + 1)));
    if (k >= d) f += s.Bd;
    x[static_cast<size_t>(k + 1)] = zoh.A * x[static_cast<size_t>(k)] + zoh.B * f;
  }
  for (long k = 0; k < samples; ++k) y[static_cast<size_t>(k)] = (s.C * x[static_cast<size_t>(k)])(0, 0);
  return y;
}

DelaySystem delayed_unity_feedback(const TransferFunction& g, double delay_s) {
  const StateSpace r = realise(g);
  if (r.D(0, 0) != 0.0) throw std::invalid_argument("delayed_unity_feedback: g must be strictly proper");
  DelaySystem s;
  s.A = r.A;
  s.Ad = -r.B * r.C;
  s.B = Eigen::MatrixXd::Zero(r.A.rows(), 1);
  s.Bd = r.B;
  s.C = r.C;
  s.delay_s = delay_s;
  return s;
}

}  // namespace flight::control
