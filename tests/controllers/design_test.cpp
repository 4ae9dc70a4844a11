// lib/control's design routines on textbook cases: c2d (ZOH, Tustin), DARE, multi-input pole
// placement, the reduced-order observer and step-response figures.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include <Eigen/Eigenvalues>

#include "flight/control/dare.hpp"
#include "flight/control/hover_model.hpp"
#include "flight/control/lti.hpp"
#include "flight/control/place.hpp"
#include "flight/control/step_metrics.hpp"

using namespace flight::control;

namespace {
StateSpace double_integrator() {
  StateSpace s;
  s.A = (Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished();
  s.B = (Eigen::MatrixXd(2, 1) << 0, 1).finished();
  s.C = (Eigen::MatrixXd(1, 2) << 1, 0).finished();
  s.D = Eigen::MatrixXd::Zero(1, 1);
  return s;
}
// Every requested pole matched by an eigenvalue of m within tol.
void expect_poles(const Eigen::MatrixXd& m, const Poles& poles, double tol) {
  const Eigen::VectorXcd ev = eigenvalues(m);
  ASSERT_EQ(static_cast<size_t>(ev.size()), poles.size());
  for (const auto& p : poles) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < ev.size(); ++i) best = std::min(best, std::abs(ev[i] - p));
    EXPECT_LT(best, tol) << "pole " << p.real() << "+" << p.imag() << "i";
  }
}
}  // namespace

TEST(C2d, ZohOfADoubleIntegratorIsExact) {
  const double T = 0.1;
  const StateSpace d = c2d_zoh(double_integrator(), T);
  EXPECT_NEAR(d.A(0, 0), 1.0, 1e-14);
  EXPECT_NEAR(d.A(0, 1), T, 1e-14);
  EXPECT_NEAR(d.A(1, 0), 0.0, 1e-14);
  EXPECT_NEAR(d.B(0, 0), T * T / 2, 1e-14);
  EXPECT_NEAR(d.B(1, 0), T, 1e-14);
}

TEST(C2d, ZohOfAFirstOrderLag) {
  // 1/(tau s + 1): a = exp(-T/tau), b = 1 - a (unit DC gain kept).
  StateSpace c{Eigen::MatrixXd::Constant(1, 1, -2.0), Eigen::MatrixXd::Constant(1, 1, 2.0),
               Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1)};
  const StateSpace d = c2d_zoh(c, 0.05);
  EXPECT_NEAR(d.A(0, 0), std::exp(-0.1), 1e-14);
  EXPECT_NEAR(d.B(0, 0), 1 - std::exp(-0.1), 1e-14);
}

TEST(C2d, TustinKeepsTheTransferFunctionAtTheWarpedFrequency) {
  // H(s) = 1/(s+1); Tustin: H_d(z) = H(2/T (z-1)/(z+1)) for every z on the unit circle.
  StateSpace c{Eigen::MatrixXd::Constant(1, 1, -1.0), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
               Eigen::MatrixXd::Zero(1, 1)};
  const double T = 0.035;
  const StateSpace d = c2d_tustin(c, T);
  EXPECT_NEAR(d.A(0, 0), (1 - T / 2) / (1 + T / 2), 1e-14);
  for (double w : {0.1, 1.0, 10.0, 50.0}) {
    const std::complex<double> z = std::exp(std::complex<double>(0, w * T));
    const std::complex<double> s = 2.0 / T * (z - 1.0) / (z + 1.0);
    const std::complex<double> hc = 1.0 / (s + 1.0);
    const std::complex<double> hd = d.C(0, 0) * d.B(0, 0) / (z - d.A(0, 0)) + d.D(0, 0);
    EXPECT_NEAR(std::abs(hc - hd), 0.0, 1e-12) << w;
  }
  // A PI controller k (s + a)/s has a pole at s = 0 -> z = 1 and DC gain k a/s: integrator kept.
  StateSpace pi{Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Constant(1, 1, 2.0 * 0.8),
                Eigen::MatrixXd::Constant(1, 1, 2.0)};
  const StateSpace pd = c2d_tustin(pi, T);
  EXPECT_NEAR(pd.A(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(pd.D(0, 0), 2.0 + 1.6 * T / 2, 1e-14);
}

TEST(Dare, ScalarCaseHasTheClosedForm) {
  // x+ = a x + b u, cost q x^2 + r u^2: s solves b^2 s^2 + (r - a^2 r - q b^2) s - q r = 0.
  const double a = 1.2, b = 0.5, q = 2.0, r = 0.3;
  Eigen::MatrixXd A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
  A << a;
  B << b;
  Q << q;
  R << r;
  const DareResult d = dare(A, B, Q, R);
  ASSERT_EQ(d.error, "");
  const double bb = r - a * a * r - q * b * b;
  const double s = (-bb + std::sqrt(bb * bb + 4 * b * b * q * r)) / (2 * b * b);
  EXPECT_NEAR(d.S(0, 0), s, 1e-10 * s);
  EXPECT_NEAR(d.K(0, 0), b * s * a / (b * b * s + r), 1e-10);
  EXPECT_LT(std::abs(a - b * d.K(0, 0)), 1.0);
}

TEST(Dare, HoverModelResidualAndStability) {
  // The 12-state hover model at 500 Hz with the thrust/torque input: unstable-free but with twelve
  // eigenvalues at z = 1 (a hard case for iterative solvers), zero weight on velocities.
  const StateSpace c = hover_model_12({0.996, 9.81, {0.01073, 0.01073, 0.02135}}, Eigen::MatrixXd::Identity(4, 4));
  const StateSpace d = c2d_zoh(c, 0.002);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(12), mx = Eigen::VectorXd::Ones(12);
  w.head(6).setOnes();
  const DareResult r = dare(d.A, d.B, bryson(w, mx), Eigen::MatrixXd::Identity(4, 4));
  ASSERT_EQ(r.error, "");
  EXPECT_LT(r.residual, 1e-10);
  EXPECT_LT(spectral_radius(d.A - d.B * r.K), 1.0);
  EXPECT_LT(r.iterations, 60);
  // S symmetric positive semi-definite.
  EXPECT_LT((r.S - r.S.transpose()).norm(), 1e-9 * r.S.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.S).eigenvalues().minCoeff(), -1e-9);
}

TEST(Dare, RefusesANonPositiveR) {
  const StateSpace d = c2d_zoh(double_integrator(), 0.1);
  const DareResult r = dare(d.A, d.B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(1, 1));
  EXPECT_NE(r.error, "");
}

TEST(Place, DoubleIntegratorMatchesAckermann) {
  // s^2 + k2 s + k1 = (s+2)(s+3): K = [6, 5].
  const StateSpace s = double_integrator();
  const PlaceResult r = place(s.A, s.B, {-2.0, -3.0});
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.K(0, 0), 6.0, 1e-9);
  EXPECT_NEAR(r.K(0, 1), 5.0, 1e-9);
}

TEST(Place, ComplexPoles) {
  const StateSpace s = double_integrator();
  const PlaceResult r = place(s.A, s.B, {{-1.0, 2.0}, {-1.0, -2.0}});
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.K(0, 0), 5.0, 1e-9);  // s^2 + 2 s + 5
  EXPECT_NEAR(r.K(0, 1), 2.0, 1e-9);
}

TEST(Place, MultiInputWithRankDeficientB) {
  // Seed 001's attitude with the integral states and four motor inputs: B is 9 x 4 of rank 3.
  Eigen::MatrixXd t(3, 4);
  t << 0, -1, 0, 1, 1, 0, -1, 0, 0.1, -0.1, 0.1, -0.1;
  const StateSpace e = with_integral_action(attitude_model({0.01, 0.01, 0.02}, t));
  Eigen::FullPivLU<Eigen::MatrixXd> lu(e.B);
  ASSERT_EQ(lu.rank(), 3);
  const Poles poles = {-6.0, -6.2, -6.4, -6.6, -6.8, -7.0, -7.2, -7.4, -7.6};
  const PlaceResult r = place(e.A, e.B, poles);
  ASSERT_EQ(r.error, "");
  expect_poles(e.A - e.B * r.K, poles, 1e-7);
}

TEST(Place, RefusesUncontrollable) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2), B(2, 1);
  B << 1, 0;
  EXPECT_NE(place(A, B, {-1.0, -2.0}).error, "");
}

TEST(ReducedObserver, PlacesTheEstimationErrorPoles) {
  const StateSpace a = attitude_model({0.01073, 0.01073, 0.02135}, Eigen::MatrixXd::Identity(3, 3));
  const Poles poles = {-20.0, -25.0, -30.0};
  const ReducedObserver o = reduced_order_observer(a.A, a.B, 3, poles);
  ASSERT_EQ(o.error, "");
  expect_poles(o.F, poles, 1e-9);
  // The estimate converges to the true rates of a system driven by some input: simulate.
  const double T = 1e-4;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6), z = Eigen::VectorXd::Zero(3);
  x.tail(3) << 0.5, -0.2, 0.1;
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector3d u(0.001 * std::sin(k * T * 3), 0.0, -0.002);
    const Eigen::VectorXd y = x.head(3);
    z += T * (o.F * z + o.Gy * y + o.Gu * u);
    x += T * (a.A * x + a.B * u);
  }
  const Eigen::VectorXd est = z + o.L * x.head(3);
  EXPECT_LT((est - x.tail(3)).norm(), 1e-3);
}

TEST(StepMetrics, SecondOrderTextbookFigures) {
  // wn = 2, zeta = 0.5: overshoot exp(-pi zeta/sqrt(1-zeta^2)) = 16.30 %, 2 % settling about
  // 4/(zeta wn) = 4 s (envelope estimate; the exact last exit is a little earlier).
  const double wn = 2.0, z = 0.5, T = 0.001;
  StateSpace c;
  c.A = (Eigen::MatrixXd(2, 2) << 0, 1, -wn * wn, -2 * z * wn).finished();
  c.B = (Eigen::MatrixXd(2, 1) << 0, wn * wn).finished();
  c.C = (Eigen::MatrixXd(1, 2) << 1, 0).finished();
  c.D = Eigen::MatrixXd::Zero(1, 1);
  const std::vector<double> y = discrete_step(c2d_zoh(c, T), 20000);
  const StepMetrics m = step_metrics(y, T);
  EXPECT_NEAR(m.final_value, 1.0, 1e-6);
  EXPECT_NEAR(m.overshoot_pct, 100 * std::exp(-M_PI * z / std::sqrt(1 - z * z)), 0.01);
  EXPECT_GT(m.settling_s, 3.0);
  EXPECT_LT(m.settling_s, 4.2);
  EXPECT_NEAR(m.rise_s, 0.82, 0.02);  // 1.64/wn for zeta = 0.5
  EXPECT_TRUE(m.settled);
  EXPECT_GT(m.iae, 0.4);
  EXPECT_LT(m.iae, 1.0);
}

TEST(StepMetrics, FirstOrderLag) {
  // 1/(s+1): rise 10-90 % = ln 9 = 2.197 s, 2 % settling ln 50 = 3.91 s, IAE = 1 s, no overshoot.
  StateSpace c{Eigen::MatrixXd::Constant(1, 1, -1.0), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
               Eigen::MatrixXd::Zero(1, 1)};
  const double T = 0.001;
  std::vector<double> y = discrete_step(c2d_zoh(c, T), 30000);
  const StepMetrics m = step_metrics(y, T);
  EXPECT_NEAR(m.rise_s, std::log(9.0), 2e-3);
  EXPECT_NEAR(m.settling_s, std::log(50.0), 2e-3);
  EXPECT_NEAR(m.overshoot_pct, 0.0, 1e-9);
  EXPECT_NEAR(m.iae, 1.0, 2e-3);
}
