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

}  // namespace
