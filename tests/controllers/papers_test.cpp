// The numbers seeds 001 and 004 print that the design routines can reproduce, computed from the
// default model file (seed 001's Table I) exactly as the plugins compute them in create().
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include <Eigen/LU>

#include "flight/control/attitude_observer_design.hpp"
#include "flight/control/hover_lqr.hpp"
#include "flight/control/hover_model.hpp"
#include "flight/control/lti.hpp"
#include "flight/control/place.hpp"
#include "flight/model/vehicle_model.hpp"

using namespace flight::control;

namespace {

flight::model::VehicleModel model_file() {
  flight::model::VehicleModel m;
  const std::string err = flight::model::load_vehicle_model(FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml", m);
  EXPECT_EQ(err, "");
  return m;
}

const Poles kSeed001Poles = {-6.0, -6.2, -6.4, -6.6, -6.8, -7.0, -7.2, -7.4, -7.6};
const Poles kSeed001Observer = {-20.0, -25.0, -30.0};

void expect_same_poles(const Eigen::VectorXcd& got, const Poles& want, double tol) {
  ASSERT_EQ(static_cast<size_t>(got.size()), want.size());
  std::vector<bool> used(want.size(), false);
  for (Eigen::Index i = 0; i < got.size(); ++i) {
    size_t best = 0;
    double d = 1e300;
    for (size_t j = 0; j < want.size(); ++j)
      if (!used[j] && std::abs(got[i] - want[j]) < d) d = std::abs(got[i] - want[j]), best = j;
    used[best] = true;
    EXPECT_LT(d, tol) << "eigenvalue " << got[i];
  }
}

}  // namespace

TEST(Seed001, HoverRotorSpeedIs429) {
  // Eq. 9 with Table I: sqrt(0.996 * 9.81 / (4 * 1.32922e-5)) = 428.7 rad/s, printed as 429.
  const auto m = model_file();
  EXPECT_NEAR(m.hover_rotor_speed(), 429.0, 0.5);
  EXPECT_NEAR(m.hover_rotor_speed(), 428.69, 0.01);
}

TEST(Seed001, AttitudeClosedLoopPolesAreThePlacedOnes) {
  const auto m = model_file();
  const AttitudeObserverDesign d = design_attitude_observer(m.inertia_kgm2, kSeed001Poles, kSeed001Observer, 0.035);
  expect_same_poles(d.closed_loop_poles, kSeed001Poles, 1e-8);
}

TEST(Seed001, PolesPlaceOnThePapersFourMotorInputsToo) {
  // Eq. 10-12: inputs are the motor-speed deviations; B (6 x 4) has rank 3 (the four motors
  // make only three torques). Our rotor numbering and FLU axes give the same matrix up to signs.
  const auto m = model_file();
  const double w = m.hover_rotor_speed(), L = m.arm_length_m, kt = m.k_thrust, kd = m.k_drag;
  Eigen::MatrixXd t(3, 4);
  t << 0, 2 * kt * L * w, 0, -2 * kt * L * w,  // roll: rotors 2 and 4 (eq. 10)
      -2 * kt * L * w, 0, 2 * kt * L * w, 0,   // pitch: rotors 1 and 3 (eq. 11)
      2 * kd * w, -2 * kd * w, 2 * kd * w, -2 * kd * w;  // yaw (eq. 12)
  const StateSpace e = with_integral_action(attitude_model(m.inertia_kgm2, t));
  EXPECT_EQ(Eigen::FullPivLU<Eigen::MatrixXd>(e.B).rank(), 3);
  const PlaceResult r = place(e.A, e.B, kSeed001Poles);
  ASSERT_EQ(r.error, "");
  expect_same_poles(eigenvalues(e.A - e.B * r.K), kSeed001Poles, 1e-7);
}

TEST(Seed001, ObserverPolesAndTheirTustinImages) {
  const auto m = model_file();
  const double T = 0.035;
  const AttitudeObserverDesign d = design_attitude_observer(m.inertia_kgm2, kSeed001Poles, kSeed001Observer, T);
  expect_same_poles(d.observer_poles, kSeed001Observer, 1e-9);
  // The paper's gain convention: eig(A22 + L_obs A12) with L_obs = -L.
  const Eigen::MatrixXd A22 = d.plant.A.bottomRightCorner(3, 3), A12 = d.plant.A.topRightCorner(3, 3);
  expect_same_poles(eigenvalues(A22 + (-d.observer.L) * A12), kSeed001Observer, 1e-9);
  // Tustin maps s to z = (1 + s T/2)/(1 - s T/2): at 35 ms, -30 -> 0.3115.
  Poles z;
  for (const auto& p : kSeed001Observer) z.push_back((1.0 + p * T / 2.0) / (1.0 - p * T / 2.0));
  expect_same_poles(eigenvalues(d.observer_discrete.A), z, 1e-9);
}

TEST(Seed001, DiscreteAttitudeLoopAt35msIsStable) {
  // The whole discrete attitude loop (ZOH plant at 35 ms, Tustin integrators and observer, the
  // algebraic loop solved as the plugin does) has every pole inside the unit circle.
  const auto m = model_file();
  const double T = 0.035;
  const AttitudeObserverDesign d = design_attitude_observer(m.inertia_kgm2, kSeed001Poles, kSeed001Observer, T);
  const StateSpace p = c2d_zoh(d.plant, T);
  const Eigen::MatrixXd K1 = d.K.leftCols(3), K2 = d.K.middleCols(3, 3), Ki = d.K.rightCols(3);
  const StateSpace& o = d.observer_discrete;
  const Eigen::MatrixXd Dy = o.D.leftCols(3), Du = o.D.rightCols(3), By = o.B.leftCols(3), Bu = o.B.rightCols(3);
  const Eigen::MatrixXd M = (Eigen::MatrixXd::Identity(3, 3) + K2 * Du).inverse();
  // State [x (6), zeta (3), xi (3), e_prev (3)] with r = 0; y = C x.
  // xi_k = xi_{k-1} + T/2 (e_k + e_{k-1}), e = y: written with xi_k as the state after the update.
  // u = M (-(K1 + K2 Dy) y - K2 Cd zeta - Ki xi_k)
  const Eigen::MatrixXd C = d.plant.C;
  Eigen::MatrixXd Acl = Eigen::MatrixXd::Zero(12, 12);
  // Use states [x, zeta, s] with s = xi_{k-1} + T/2 e_{k-1}: xi_k = s + T/2 y_k, s_{k+1} = xi_k + T/2 y_k.
  const Eigen::MatrixXd Ky = M * (-(K1 + K2 * Dy) - Ki * (T / 2) ), Kz = M * (-K2 * o.C), Ks = M * (-Ki);
  // u = Ky C x + Kz zeta + Ks s
  Acl.block(0, 0, 6, 6) = p.A + p.B * Ky * C;
  Acl.block(0, 6, 6, 3) = p.B * Kz;
  Acl.block(0, 9, 6, 3) = p.B * Ks;
  Acl.block(6, 0, 3, 6) = By * C + Bu * Ky * C;
  Acl.block(6, 6, 3, 3) = o.A + Bu * Kz;
  Acl.block(6, 9, 3, 3) = Bu * Ks;
  Acl.block(9, 0, 3, 6) = T * C;
  Acl.block(9, 9, 3, 3) = Eigen::MatrixXd::Identity(3, 3);
  const double rho = spectral_radius(Acl);
  EXPECT_LT(rho, 1.0);
  // Close to the continuous design: the slowest pole -6.0 maps to exp(-6.0 * 0.035) = 0.81.
  EXPECT_GT(rho, 0.7);
}

TEST(Seed004, BrysonWeightsFollowThePapersChoices) {
  const auto m = model_file();
  const HoverLqrSettings s;  // the plugin's defaults
  const HoverLqr d = design_hover_lqr({m.mass_kg, m.gravity_mps2, m.inertia_kgm2}, m.allocation(), 0.002, s,
                                      m.hover_rotor_speed(), m.rotor_speed_max_radps);
  ASSERT_EQ(d.Q.rows(), 12);
  ASSERT_EQ(d.R.rows(), 4);
  // Eq. 13: Q_ii = alpha_i^2 / x_max^2; alpha = 0 on v_x, v_y, v_z and the rates.
  for (int i = 6; i < 12; ++i) EXPECT_EQ(d.Q(i, i), 0.0) << i;
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(d.Q(i, i), 1.0 / (1.0 * 1.0));
  // The largest alpha on roll, pitch, yaw.
  for (int i = 3; i < 6; ++i) EXPECT_DOUBLE_EQ(d.Q(i, i), 4.0 / (1.0 * 1.0));
  EXPECT_GT(s.weight_angle, s.weight_position);
  // Eq. 14 with u_max = w_max^2 - w_hover^2 = 900^2 - 428.69^2.
  const double umax = 900.0 * 900.0 - m.hover_rotor_speed() * m.hover_rotor_speed();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(d.R(i, i), 1.0 / (umax * umax), 1e-20);
  EXPECT_TRUE((d.Q - Eigen::MatrixXd(d.Q.diagonal().asDiagonal())).isZero(0.0));
}

TEST(Seed004, DiscreteClosedLoopPolesInsideTheUnitCircle) {
  const auto m = model_file();
  for (double T : {0.002, 0.01, 0.035}) {
    for (bool integral : {false, true}) {
      HoverLqrSettings s;
      s.integral = integral;
      const HoverLqr d = design_hover_lqr({m.mass_kg, m.gravity_mps2, m.inertia_kgm2}, m.allocation(), T, s,
                                          m.hover_rotor_speed(), m.rotor_speed_max_radps);
      EXPECT_LT(d.residual, 1e-10) << T;
      EXPECT_LT(d.closed_loop_poles.cwiseAbs().maxCoeff(), 1.0) << T << " integral " << integral;
      EXPECT_EQ(d.closed_loop_poles.size(), integral ? 15 : 12);
    }
  }
}
