// The `effects:` section of the model file and the truth plant: each effect read from YAML, off by
// default, and doing what its formula in effects.hpp says when RigidBodyPlant applies it.
#include "flight/model/effects.hpp"

#include <array>
#include <cmath>
#include <gtest/gtest.h>

#include "flight/model/rigid_body.hpp"
#include "flight/model/vehicle_model.hpp"

namespace fm = flight::model;

namespace {

std::array<double, fm::kMaxRotors> uniform(double w, int n = 4) {
  std::array<double, fm::kMaxRotors> a{};
  for (int i = 0; i < n; ++i) a[static_cast<size_t>(i)] = w;
  return a;
}

// A plant hovering level at height z with its rotors already at the hover speed.
fm::RigidBodyPlant hovering(const fm::VehicleModel& m, double z = 5.0) {
  fm::RigidBodyPlant p(m);
  p.state().position_m = {0, 0, z};
  p.state().rotor_radps = uniform(m.hover_rotor_speed());
  return p;
}

TEST(Effects, OffByDefaultAndInTheShippedModel) {
  fm::VehicleModel m;
  EXPECT_FALSE(m.effects.any());
  ASSERT_EQ(fm::load_vehicle_model(FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml", m), "");
  EXPECT_FALSE(m.effects.any());
}

TEST(Effects, ParsedFromTheModelFile) {
  fm::VehicleModel m;
  const std::string yaml =
      "effects:\n"
      "  rotor_drag: {enabled: true, dx_per_s: 0.4, dy_per_s: 0.5, dz_per_s: 0.1}\n"
      "  motor_lag: {enabled: true, tau_up_s: 0.05, tau_down_s: 0.08}\n"
      "  transport_delay: {enabled: false, delay_s: 0.03}\n"
      "  thrust_scale: {enabled: true, scale: 0.9}\n"
      "  mass_error: {enabled: true, payload_kg: 0.2}\n"
      "  ground_effect: {enabled: true, rotor_radius_m: 0.12}\n";
  ASSERT_EQ(fm::parse_vehicle_model(yaml, m), "");
  EXPECT_TRUE(m.effects.rotor_drag.enabled);
  EXPECT_DOUBLE_EQ(m.effects.rotor_drag.dy_per_s, 0.5);
  EXPECT_DOUBLE_EQ(m.effects.motor_lag.tau_down_s, 0.08);
  EXPECT_FALSE(m.effects.transport_delay.enabled);
  EXPECT_DOUBLE_EQ(m.effects.transport_delay.delay_s, 0.03);
  EXPECT_DOUBLE_EQ(m.effects.thrust_scale.scale, 0.9);
  EXPECT_DOUBLE_EQ(m.effects.mass_error.payload_kg, 0.2);
  EXPECT_DOUBLE_EQ(m.effects.ground_effect.rotor_radius_m, 0.12);

  // What format_vehicle_model writes reads back the same.
  fm::VehicleModel back;
  ASSERT_EQ(fm::parse_vehicle_model(fm::format_vehicle_model(m), back), "");
  EXPECT_TRUE(back.effects.motor_lag.enabled);
  EXPECT_DOUBLE_EQ(back.effects.motor_lag.tau_up_s, 0.05);
  EXPECT_FALSE(back.effects.transport_delay.enabled);
  EXPECT_DOUBLE_EQ(back.effects.ground_effect.rotor_radius_m, 0.12);
  EXPECT_DOUBLE_EQ(back.mass_kg, m.mass_kg);
}

TEST(Effects, TyposAndImpossibleValuesAreRefused) {
  fm::VehicleModel m;
  EXPECT_NE(fm::parse_vehicle_model("effects:\n  rotor_dreg: {enabled: true}\n", m), "");
  EXPECT_NE(fm::parse_vehicle_model("effects:\n  rotor_drag: {enabled: true, d: 1}\n", m), "");
  EXPECT_NE(fm::parse_vehicle_model("effects:\n  motor_lag: {enabled: true, tau_up_s: 0}\n", m), "");
  EXPECT_NE(fm::parse_vehicle_model("effects:\n  mass_error: {enabled: true, payload_kg: -2}\n", m), "");
  EXPECT_NE(fm::parse_vehicle_model("effects:\n  thrust_scale: {enabled: maybe}\n", m), "");
}

// Faessler et al. 2018: a_d = -R D R^T v. Yawed by 90 deg, world x is body -y, so dy acts on it.
TEST(Effects, RotorDragIsLinearInBodyVelocity) {
  fm::VehicleModel m;
  m.effects.rotor_drag = {true, 0.4, 0.7, 0.1};
  auto p = hovering(m);
  p.state().velocity_mps = {2.0, 0.0, -1.0};
  auto d = p.derivative(p.state(), p.state().rotor_radps);
  EXPECT_NEAR(d.dvelocity.x(), -0.4 * 2.0, 1e-9);
  EXPECT_NEAR(d.dvelocity.z(), +0.1 * 1.0, 1e-9);
  p.state().attitude = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  d = p.derivative(p.state(), p.state().rotor_radps);
  EXPECT_NEAR(d.dvelocity.x(), -0.7 * 2.0, 1e-9);
  EXPECT_NEAR(d.dvelocity.y(), 0.0, 1e-9);
}

// First order with a different time constant up and down: after one time constant the rotor has
// covered 1 - 1/e of the step.
TEST(Effects, MotorLagUpAndDown) {
  fm::VehicleModel m;
  m.effects.motor_lag = {true, 0.05, 0.1};
  for (const auto& [from, to, tau] : {std::tuple{300.0, 500.0, 0.05}, std::tuple{500.0, 300.0, 0.1}}) {
    fm::RigidBodyPlant p(m);
    p.state().position_m = {0, 0, 50};
    p.state().rotor_radps = uniform(from);
    const int steps = static_cast<int>(std::lround(tau / 1e-4));
    for (int k = 0; k < steps; ++k) p.step(1e-4, uniform(to));
    EXPECT_NEAR(p.state().rotor_radps[0], from + (to - from) * (1 - std::exp(-1.0)), 0.05) << from << " -> " << to;
  }
}

TEST(Effects, TransportDelayHoldsTheOldCommand) {
  fm::VehicleModel m;
  m.effects.transport_delay = {true, 0.03};
  auto p = hovering(m, 50.0);
  const double w0 = p.state().rotor_radps[0];
  for (int k = 0; k < 29; ++k) p.step(1e-3, uniform(600.0));
  // The rotors have seen nothing of the new command yet; hold-before-first-arrival is "no command",
  // so the rotors slow towards the idle speed instead.
  EXPECT_LT(p.state().rotor_radps[0], w0);
  for (int k = 0; k < 150; ++k) p.step(1e-3, uniform(600.0));
  EXPECT_GT(p.state().rotor_radps[0], 590.0);

  // With a steady stream of commands, a change shows exactly the delay later.
  fm::RigidBodyPlant q = hovering(m, 50.0);
  const double hover = m.hover_rotor_speed();
  for (int k = 0; k < 600; ++k) q.step(1e-3, uniform(hover));
  const double before = q.state().rotor_radps[0];
  for (int k = 0; k < 30; ++k) q.step(1e-3, uniform(700.0));
  EXPECT_NEAR(q.state().rotor_radps[0], before, 1e-6);
  for (int k = 0; k < 5; ++k) q.step(1e-3, uniform(700.0));
  EXPECT_GT(q.state().rotor_radps[0], before + 50.0);
}

TEST(Effects, ThrustScaleScalesThrustAndRollPitchTorque) {
  fm::VehicleModel m;
  m.effects.thrust_scale = {true, 0.9};
  auto p = hovering(m);
  auto d = p.derivative(p.state(), p.state().rotor_radps);
  EXPECT_NEAR(d.dvelocity.z(), m.gravity_mps2 * (0.9 - 1.0), 1e-9);
  auto w = uniform(m.hover_rotor_speed());
  w[1] += 20.0;  // rotor 2 on +y: a roll torque, and a yaw torque
  const auto nominal = p.wrench(w), scaled = p.effective_wrench(w, 5.0);
  EXPECT_NEAR(scaled[1], 0.9 * nominal[1], 1e-12);
  EXPECT_NEAR(scaled[3], nominal[3], 1e-15);
}

TEST(Effects, MassErrorAddsPayload) {
  fm::VehicleModel m;
  m.effects.mass_error = {true, 0.25};
  auto p = hovering(m);
  const auto d = p.derivative(p.state(), p.state().rotor_radps);
  EXPECT_NEAR(d.dvelocity.z(), m.mass_kg * m.gravity_mps2 / (m.mass_kg + 0.25) - m.gravity_mps2, 1e-9);
}

// Cheeseman-Bennett: at z = R the thrust ratio is 1 / (1 - 1/16) = 16/15; far up it is 1.
TEST(Effects, GroundEffectFollowsCheesemanBennett) {
  EXPECT_NEAR(fm::ground_effect_ratio(0.1, 0.1), 16.0 / 15.0, 1e-12);
  EXPECT_NEAR(fm::ground_effect_ratio(0.0, 0.1), 4.0 / 3.0, 1e-12);  // held below z = R/2
  fm::VehicleModel m;
  m.effects.ground_effect = {true, 0.1};
  auto low = hovering(m, 0.1), high = hovering(m, 10.0);
  EXPECT_NEAR(low.derivative(low.state(), low.state().rotor_radps).dvelocity.z(), m.gravity_mps2 / 15.0, 1e-9);
  EXPECT_NEAR(high.derivative(high.state(), high.state().rotor_radps).dvelocity.z(),
              m.gravity_mps2 * (fm::ground_effect_ratio(10.0, 0.1) - 1.0), 1e-12);
  EXPECT_LT(std::abs(high.derivative(high.state(), high.state().rotor_radps).dvelocity.z()), 1e-3);
}

// Seed 000 eq. 8 per body axis: at 3 m/s along x, F = 1/2 rho CdS v^2 against the motion.
TEST(Effects, QuadraticDragIsQuadraticInAirspeed) {
  fm::VehicleModel m;
  m.effects.quadratic_drag = {true, 0.04, 0.05, 0.06, 1.2};
  auto p = hovering(m);
  p.state().velocity_mps = {3.0, 0.0, -2.0};
  const auto d = p.derivative(p.state(), p.state().rotor_radps);
  EXPECT_NEAR(d.dvelocity.x(), -0.5 * 1.2 * 0.04 * 9.0 / m.mass_kg, 1e-9);
  EXPECT_NEAR(d.dvelocity.z(), +0.5 * 1.2 * 0.06 * 4.0 / m.mass_kg, 1e-9);
}

// A centre of gravity at (1 cm, -2 cm) from the rotors' centre: the hovering thrust T makes the
// torque (-y T, x T, 0) = (0.02 T, 0.01 T, 0) and no force.
TEST(Effects, CogOffsetMakesTorqueProportionalToThrust) {
  fm::VehicleModel m;
  m.effects.cog_offset = {true, 0.01, -0.02};
  auto p = hovering(m);
  const auto d = p.derivative(p.state(), p.state().rotor_radps);
  const double t = m.mass_kg * m.gravity_mps2;
  EXPECT_NEAR(d.domega.x() * m.inertia_kgm2.x(), 0.02 * t, 1e-9);
  EXPECT_NEAR(d.domega.y() * m.inertia_kgm2.y(), 0.01 * t, 1e-9);
  EXPECT_NEAR(d.domega.z(), 0.0, 1e-12);
  EXPECT_NEAR(d.dvelocity.z(), 0.0, 1e-9);  // no force
}

// The charge drawn follows the shaft power; the rotors settle at (1 - loss q) times the command.
TEST(Effects, BatterySagLowersTheSpeedWithChargeDrawn) {
  fm::VehicleModel m;
  m.effects.battery_sag = {true, 2.0, 11.1, 0.7};
  auto p = hovering(m, 50.0);
  const double w = m.hover_rotor_speed();
  for (int k = 0; k < 10000; ++k) p.step(1e-3, uniform(w));
  // The current falls with the speed: the charge lies between what the first and the last speed draw.
  auto amps = [&](double s) { return 4 * m.k_drag * s * s * s / (0.7 * 11.1); };
  const double q = p.charge_drawn_ah(), w_end = p.state().rotor_radps[0];
  EXPECT_LT(q, amps(w) * 10.0 / 3600.0);
  EXPECT_GT(q, amps(w_end) * 10.0 / 3600.0);
  EXPECT_NEAR(w_end, w * (1.0 - 2.0 * q), 0.5);
  EXPECT_LT(p.state().rotor_radps[0], w - 5.0);
}

TEST(Effects, WeakMotorReachesItsGainTimesTheCommand) {
  fm::VehicleModel m;
  m.effects.weak_motor = {true, 3, 0.8};
  auto p = hovering(m, 50.0);
  for (int k = 0; k < 300; ++k) p.step(1e-3, uniform(500.0));
  EXPECT_NEAR(p.state().rotor_radps[2], 400.0, 0.1);
  EXPECT_NEAR(p.state().rotor_radps[0], 500.0, 0.1);
}

// Rotor inertia: accelerating rotors 1 and 3 (drag torque +z) turns the body by J_r w' about +z;
// spinning those rotors faster while rolling makes the gyroscopic torque J_r W (w_y, -w_x, 0).
TEST(Effects, RotorGyroReactionAndGyroscopicTorque) {
  fm::VehicleModel m;
  m.effects.rotor_gyro = {true, 5e-5};
  auto p = hovering(m);
  const double w = m.hover_rotor_speed();
  auto cmd = uniform(w);
  cmd[0] += 40.0;
  cmd[2] += 40.0;
  const auto d = p.derivative(p.state(), cmd);
  const double accel = 40.0 / m.motor_time_constant_s;
  const double drag_yaw = 0.0;  // speeds are still equal: no drag torque yet
  EXPECT_NEAR(d.domega.z() * m.inertia_kgm2.z(), drag_yaw + 5e-5 * 2.0 * accel, 1e-9);
  p.state().rotor_radps[0] += 30.0;
  p.state().omega_radps = {0.5, 0.0, 0.0};
  const auto e = p.derivative(p.state(), p.state().rotor_radps);
  fm::VehicleModel plain;
  auto q = hovering(plain);
  q.state().rotor_radps = p.state().rotor_radps;
  q.state().omega_radps = p.state().omega_radps;
  const auto f = q.derivative(q.state(), q.state().rotor_radps);
  // W = +30 rad/s: extra torque about y is -J_r W w_x.
  EXPECT_NEAR((e.domega.y() - f.domega.y()) * m.inertia_kgm2.y(), -5e-5 * 30.0 * 0.5, 1e-9);
}

// Wind acts through drag on the airspeed: standing still in a 2 m/s wind along x is pushed like
// flying at -2 m/s; gusts have the stated spread.
TEST(Effects, WindPushesThroughDragAndGusts) {
  fm::VehicleModel m;
  m.effects.rotor_drag = {true, 0.4, 0.4, 0.2};
  m.effects.wind = {true, 2.0, 0.0, 0.0, 0.0, 1.0, 1};
  auto p = hovering(m);
  const auto d = p.derivative(p.state(), p.state().rotor_radps);
  EXPECT_NEAR(d.dvelocity.x(), 0.4 * 2.0, 1e-9);

  m.effects.wind = {true, 0.0, 0.0, 0.0, 0.5, 0.2, 7};
  auto g = hovering(m, 1000.0);
  double s2 = 0.0;
  const int steps = 200000;
  for (int k = 0; k < steps; ++k) {
    g.step(1e-3, uniform(m.hover_rotor_speed()));
    s2 += g.gust().squaredNorm() / 3.0;
  }
  EXPECT_NEAR(std::sqrt(s2 / steps), 0.5, 0.05);

  fm::VehicleModel bad;
  EXPECT_NE(fm::parse_vehicle_model("effects:\n  wind: {enabled: true, vx_mps: 2}\n", bad), "");
  EXPECT_NE(fm::parse_vehicle_model("effects:\n  weak_motor: {enabled: true, motor: 5, gain: 0.9}\n", bad), "");
  EXPECT_EQ(fm::parse_vehicle_model("effects:\n  weak_motor: {enabled: true, motor: 2, gain: 0.9}\n", bad), "");
  EXPECT_EQ(bad.effects.weak_motor.motor, 2);
  fm::VehicleModel back;
  ASSERT_EQ(fm::parse_vehicle_model(fm::format_vehicle_model(bad), back), "");
  EXPECT_EQ(back.effects.weak_motor.motor, 2);
  EXPECT_DOUBLE_EQ(back.effects.weak_motor.gain, 0.9);
}

}  // namespace
