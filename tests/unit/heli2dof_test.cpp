// The 2-DOF helicopter of seed 002 (eq. 1-4, Table I): the linearisation at the pitch-zero trim
// against the paper's (9)-(10) and against a numerical Jacobian of the nonlinear model, the trim,
// energy conservation and dissipation, a steady yaw rate, the pitch stops and the model file.
#include "flight/model/heli2dof.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/LU>

namespace fm = flight::model;

namespace {

fm::Heli2DofModel table1() { return fm::Heli2DofModel{}; }

TEST(Heli2Dof, LinearisationAtPitchZeroIsThePapersAB) {
  const fm::Heli2DofModel m = table1();
  const fm::Heli2DofLinear l = fm::linearise_heli2dof(m, 0.0);
  // (9)-(10) written out from Table I: Jp + m l^2 = 0.038 + 1.387 * 0.186^2 = 0.085985,
  // Jy + m l^2 = 0.090985.
  const double jp = 0.038 + 1.387 * 0.186 * 0.186, jy = 0.043 + 1.387 * 0.186 * 0.186;
  EXPECT_NEAR(jp, 0.085985, 1e-6);
  EXPECT_NEAR(l.A(2, 2), -0.800 / jp, 1e-12);
  EXPECT_NEAR(l.A(3, 3), -0.318 / jy, 1e-12);
  EXPECT_NEAR(l.A(2, 2), -9.3040, 1e-4);  // a33
  EXPECT_NEAR(l.A(3, 3), -3.4951, 1e-4);  // a44
  EXPECT_NEAR(l.B(2, 0), 2.3725, 1e-4);
  EXPECT_NEAR(l.B(2, 1), 0.06978, 1e-5);
  EXPECT_NEAR(l.B(3, 0), 0.23081, 1e-5);
  EXPECT_NEAR(l.B(3, 1), 0.79134, 1e-5);
  // Nothing else: no stiffness at pitch 0 and no coupling through the rates at rest.
  EXPECT_EQ(l.A(2, 0), 0.0);
  EXPECT_EQ(l.A(2, 3), 0.0);
  EXPECT_EQ(l.A(3, 2), 0.0);
  EXPECT_EQ(l.C(0, 0), 1.0);
  EXPECT_EQ(l.C(1, 1), 1.0);
}

// The analytic A and B equal the Jacobians of the nonlinear right-hand side at the trim, at
// pitch 0 and off it (where gravity adds a stiffness term and the yaw inertia shrinks).
TEST(Heli2Dof, LinearisationMatchesTheNonlinearModelsJacobian) {
  const fm::Heli2DofModel m = table1();
  for (double p0 : {0.0, 0.3, -0.4}) {
    const fm::Heli2DofLinear l = fm::linearise_heli2dof(m, p0);
    fm::Heli2DofState x0(p0, 0.2, 0.0, 0.0);
    const double h = 1e-6;
    for (int j = 0; j < 4; ++j) {
      fm::Heli2DofState dx = fm::Heli2DofState::Zero();
      dx[j] = h;
      const fm::Heli2DofState col =
          (fm::heli2dof_derivative(m, x0 + dx, l.trim_v) - fm::heli2dof_derivative(m, x0 - dx, l.trim_v)) / (2 * h);
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(col[i], l.A(i, j), 1e-6) << "A(" << i << "," << j << ") at " << p0;
    }
    for (int j = 0; j < 2; ++j) {
      fm::Heli2DofInput du = fm::Heli2DofInput::Zero();
      du[j] = h;
      const fm::Heli2DofState col =
          (fm::heli2dof_derivative(m, x0, l.trim_v + du) - fm::heli2dof_derivative(m, x0, l.trim_v - du)) / (2 * h);
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(col[i], l.B(i, j), 1e-6) << "B(" << i << "," << j << ") at " << p0;
    }
    // The trim is an equilibrium.
    EXPECT_LT(fm::heli2dof_derivative(m, x0, l.trim_v).norm(), 1e-12) << p0;
  }
}

TEST(Heli2Dof, TrimVoltagesHoldPitchZero) {
  const fm::Heli2DofModel m = table1();
  const fm::Heli2DofInput trim = fm::heli2dof_trim(m, 0.0);
  // m g l = 2.531 N m against Kp1 Vp + Kp2 Vy, and no yaw torque: Vp 12.51 V, Vy -3.65 V.
  EXPECT_NEAR(trim[0], 12.51, 0.01);
  EXPECT_NEAR(trim[1], -3.65, 0.01);
  fm::Heli2DofPlant plant(m);
  for (int k = 0; k < 5000; ++k) plant.step(0.001, trim);
  EXPECT_NEAR(plant.state()[0], 0.0, 1e-9);
  EXPECT_NEAR(plant.state()[1], 0.0, 1e-9);
  // Without power the body falls onto its lower stop and stays there.
  fm::Heli2DofPlant off(m);
  for (int k = 0; k < 3000; ++k) off.step(0.001, fm::Heli2DofInput::Zero());
  EXPECT_DOUBLE_EQ(off.state()[0], m.pitch_limits_rad[0]);
  EXPECT_TRUE(off.at_stop());
}

// (1)-(4) are Euler-Lagrange equations: with no damping and no input, T + V is conserved while
// the body swings (a pendulum about pitch -pi/2, stops moved out of the way) and spins (RK4 at
// 1 kHz keeps it to 1e-8); with the damping it only falls.
TEST(Heli2Dof, EnergyIsConservedWithoutDampingAndFallsWithIt) {
  fm::Heli2DofModel m = table1();
  m.bp_nms = m.by_nms = 0.0;
  m.pitch_limits_rad = {-10.0, 10.0};
  fm::Heli2DofPlant plant(m);
  plant.state() << 0.3, 0.0, 0.5, 2.0;
  const double e0 = fm::heli2dof_energy(m, plant.state());
  double worst = 0.0, min_pitch = 1.0;
  for (int k = 0; k < 2000; ++k) {
    plant.step(0.001, fm::Heli2DofInput::Zero());
    worst = std::max(worst, std::abs(fm::heli2dof_energy(m, plant.state()) - e0));
    min_pitch = std::min(min_pitch, plant.state()[0]);
    ASSERT_FALSE(plant.at_stop());
  }
  EXPECT_LT(worst, 1e-8 * std::abs(e0) + 1e-10);
  EXPECT_LT(min_pitch, -M_PI / 2);  // it really swung, through the coupling terms' whole range

  fm::Heli2DofModel d = table1();
  d.pitch_limits_rad = {-10.0, 10.0};
  fm::Heli2DofPlant damped(d);
  damped.state() << 0.3, 0.0, 0.5, 2.0;
  double prev = fm::heli2dof_energy(d, damped.state());
  for (int k = 0; k < 2000; ++k) {
    damped.step(0.001, fm::Heli2DofInput::Zero());
    const double e = fm::heli2dof_energy(d, damped.state());
    EXPECT_LE(e, prev + 1e-12) << k;
    prev = e;
  }
}

// Holding pitch 0 while the motors make a yaw torque tau: the yaw rate settles at tau / By
// (at pitch 0 the centripetal and Coriolis terms vanish, so pitch stays put).
TEST(Heli2Dof, SteadyYawRateIsTorqueOverDamping) {
  const fm::Heli2DofModel m = table1();
  const double tau = 0.05;
  Eigen::Matrix2d k;
  k << m.kp1_nm_per_v, m.kp2_nm_per_v, m.ky1_nm_per_v, m.ky2_nm_per_v;
  const fm::Heli2DofInput u = k.inverse() * Eigen::Vector2d(m.mass_kg * m.gravity_mps2 * m.arm_m, tau);
  fm::Heli2DofPlant plant(m);
  for (int k2 = 0; k2 < 5000; ++k2) plant.step(0.001, u);
  EXPECT_NEAR(plant.state()[3], tau / m.by_nms, 1e-5);
  EXPECT_NEAR(plant.state()[0], 0.0, 1e-9);
  // The yaw time constant is the linear model's 1/|a44|: after that long, 1 - exp(-1) of the rate.
  fm::Heli2DofPlant p2(m);
  const double t1 = -1.0 / fm::linearise_heli2dof(m).A(3, 3);
  const int n = static_cast<int>(std::lround(t1 / 0.001));
  for (int k2 = 0; k2 < n; ++k2) p2.step(0.001, u);
  EXPECT_NEAR(p2.state()[3], (1.0 - std::exp(-1.0)) * tau / m.by_nms, 2e-3 * tau / m.by_nms);
}

TEST(Heli2Dof, VoltagesAreClippedToTheAmplifiers) {
  fm::Heli2DofPlant plant(table1());
  plant.step(0.001, fm::Heli2DofInput(100.0, -NAN));
  EXPECT_DOUBLE_EQ(plant.applied()[0], 24.0);
  EXPECT_DOUBLE_EQ(plant.applied()[1], 0.0);
}

TEST(Heli2Dof, ModelFile) {
  fm::Heli2DofModel m;
  ASSERT_EQ(fm::load_heli2dof_model(FLIGHT_SOURCE_DIR "/deploy/models/heli2dof.yaml", m), "");
  const fm::Heli2DofModel d;
  EXPECT_EQ(m.name, "seed002_heli2dof");
  EXPECT_DOUBLE_EQ(m.kp1_nm_per_v, d.kp1_nm_per_v);
  EXPECT_DOUBLE_EQ(m.ky2_nm_per_v, d.ky2_nm_per_v);
  EXPECT_DOUBLE_EQ(m.bp_nms, d.bp_nms);
  EXPECT_DOUBLE_EQ(m.arm_m, d.arm_m);
  EXPECT_DOUBLE_EQ(m.voltage_max_v[1], 24.0);
  fm::Heli2DofModel x;
  EXPECT_NE(fm::parse_heli2dof_model("kind: heli2dof\nmas_kg: 1\n", x).find("unknown key 'mas_kg'"), std::string::npos);
  EXPECT_NE(fm::parse_heli2dof_model("kind: quadrotor\n", x).find("kind"), std::string::npos);
  EXPECT_NE(fm::parse_heli2dof_model("jp_kgm2: -1\n", x).find("jp_kgm2"), std::string::npos);
  EXPECT_NE(fm::parse_heli2dof_model("voltage_max_v: [5, 5]\n", x).find("cannot hold pitch 0"), std::string::npos);
  EXPECT_NE(fm::parse_heli2dof_model("pitch_limits_rad: [1]\n", x).find("two numbers"), std::string::npos);
  EXPECT_EQ(fm::parse_heli2dof_model("mass_kg: 1.0\n", x), "");
  EXPECT_DOUBLE_EQ(x.mass_kg, 1.0);
}

}  // namespace
