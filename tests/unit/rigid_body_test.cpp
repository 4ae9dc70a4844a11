// RigidBodyPlant: hover equilibrium, free fall and ground contact, torque signs against seed 001's
// linearisation, and conservation laws of the torque-free rigid body.
#include "flight/model/rigid_body.hpp"

#include <array>
#include <cmath>
#include <gtest/gtest.h>

namespace fm = flight::model;

namespace {

constexpr double kDt = 1e-3;

std::array<double, fm::kMaxRotors> uniform(double w, int n = 4) {
  std::array<double, fm::kMaxRotors> a{};
  for (int i = 0; i < n; ++i) a[static_cast<size_t>(i)] = w;
  return a;
}

void run(fm::RigidBodyPlant& p, double seconds, const std::array<double, fm::kMaxRotors>& cmd) {
  const int steps = static_cast<int>(std::lround(seconds / kDt));
  for (int k = 0; k < steps; ++k) p.step(kDt, cmd);
}

TEST(RigidBody, HoverSpeedHoldsPosition) {
  const fm::VehicleModel m;
  fm::RigidBodyPlant p(m);
  const auto hover = uniform(m.hover_rotor_speed());
  p.state().position_m = {0.0, 0.0, 1.0};
  p.state().rotor_radps = hover;
  run(p, 1.0, hover);
  EXPECT_LT(std::abs(p.state().position_m.z() - 1.0), 1e-6);
  EXPECT_LT(p.state().position_m.head<2>().norm(), 1e-9);
  EXPECT_LT(p.state().omega_radps.norm(), 1e-9);  // balanced rotors: no torque
  EXPECT_FALSE(p.landed());
  EXPECT_FALSE(p.crashed());
  // An ideal accelerometer at hover reads +g along body z.
  EXPECT_NEAR(p.specific_force().z(), m.gravity_mps2, 1e-6);
}

// With zero thrust the only force is gravity; RK4 integrates constant acceleration exactly, so
// the only error left is round-off.
TEST(RigidBody, FreeFallIsExactParabola) {
  const fm::VehicleModel m;
  fm::RigidBodyPlant p(m);
  p.state().position_m = {0.0, 0.0, 10.0};
  const auto off = uniform(0.0);
  const int steps = 1000;
  for (int k = 0; k < steps; ++k) p.step(kDt, off);
  const double t = steps * kDt;
  const double z = 10.0 - 0.5 * m.gravity_mps2 * t * t;
  EXPECT_NEAR(p.state().position_m.z(), z, 1e-9 * z);
  EXPECT_NEAR(p.state().velocity_mps.z(), -m.gravity_mps2 * t, 1e-9 * m.gravity_mps2 * t);
  EXPECT_FALSE(p.landed());
  // The accelerometer of a falling body reads zero.
  EXPECT_LT(p.specific_force().norm(), 1e-9);
}

TEST(RigidBody, GroundStopsTheFallAndHardImpactCrashes) {
  const fm::VehicleModel m;
  fm::RigidBodyPlant p(m);
  p.state().position_m = {0.0, 0.0, 10.0};
  const auto off = uniform(0.0);
  // The fall takes sqrt(2 h / g) = 1.43 s; run well past it and watch every step.
  for (int k = 0; k < 3000; ++k) {
    p.step(kDt, off);
    ASSERT_GE(p.state().position_m.z(), 0.0) << "below ground at step " << k;
  }
  EXPECT_EQ(p.state().position_m.z(), 0.0);
  EXPECT_TRUE(p.landed());
  EXPECT_EQ(p.state().velocity_mps.norm(), 0.0);
  // Touch-down at ~14 m/s is far above crash_speed_mps (2 m/s).
  EXPECT_TRUE(p.crashed());
}

// Dropped from 0.1 m the vehicle lands at 1.4 m/s: landed, but not a crash.
TEST(RigidBody, GentleTouchDownIsNotACrash) {
  const fm::VehicleModel m;
  fm::RigidBodyPlant p(m);
  p.state().position_m = {0.0, 0.0, 0.1};
  run(p, 1.0, uniform(0.0));
  EXPECT_TRUE(p.landed());
  EXPECT_FALSE(p.crashed());
  EXPECT_EQ(p.state().position_m.z(), 0.0);
}

// Dropped from 0.5 m it lands at 3.1 m/s, just above the 2 m/s limit.
TEST(RigidBody, ImpactAboveCrashSpeedCrashes) {
  const fm::VehicleModel m;
  fm::RigidBodyPlant p(m);
  p.state().position_m = {0.0, 0.0, 0.5};
  run(p, 1.0, uniform(0.0));
  EXPECT_TRUE(p.landed());
  EXPECT_TRUE(p.crashed());
}

// On the ground with less than hover thrust the vehicle stays put and landed.
TEST(RigidBody, RestsOnGroundBelowHoverThrust) {
  const fm::VehicleModel m;
  fm::RigidBodyPlant p(m);
  const auto idle = uniform(0.5 * m.hover_rotor_speed());
  p.state().rotor_radps = idle;
  run(p, 0.5, idle);
  EXPECT_TRUE(p.landed());
  EXPECT_FALSE(p.crashed());
  EXPECT_EQ(p.state().position_m.z(), 0.0);
  // The ground carries the weight, so the accelerometer reads +g, as at hover.
  EXPECT_NEAR(p.specific_force().z(), m.gravity_mps2, 1e-12);
}

// Seed 001 eq. 10-12 linearised about hover: J dphi'' = 2 k_th L w dw, per rotor, with the signs of
// the "plus" layout in vehicle_model.hpp. A 0.5 rad/s step is small enough that the quadratic term
// (dw / 2w = 0.06 %) stays well inside the 1 % tolerance.
class TorqueSigns : public ::testing::Test {
 protected:
  static constexpr double kDw = 0.5;
  fm::VehicleModel m;
  double w = m.hover_rotor_speed();

  // Body angular acceleration with the given rotors (0-based) kDw above hover, at rest.
  Eigen::Vector3d domega(std::initializer_list<int> raised) const {
    fm::RigidBodyPlant p(m);
    fm::PlantState s;
    s.position_m.z() = 1.0;
    s.rotor_radps = uniform(w);
    for (int i : raised) s.rotor_radps[static_cast<size_t>(i)] += kDw;
    return p.derivative(s, s.rotor_radps).domega;
  }
};

TEST_F(TorqueSigns, Rotor2GivesPositiveRoll) {
  const Eigen::Vector3d a = domega({1});
  const double lin = 2 * m.k_thrust * m.arm_length_m * w * kDw / m.inertia_kgm2.x();
  EXPECT_GT(a.x(), 0.0);
  EXPECT_NEAR(a.x(), lin, 0.01 * lin);
  EXPECT_EQ(a.y(), 0.0);
  EXPECT_LT(a.z(), 0.0);  // rotor 2 reacts with -z yaw torque
}

TEST_F(TorqueSigns, Rotor1GivesNegativePitch) {
  const Eigen::Vector3d a = domega({0});
  const double lin = 2 * m.k_thrust * m.arm_length_m * w * kDw / m.inertia_kgm2.y();
  EXPECT_LT(a.y(), 0.0);
  EXPECT_NEAR(a.y(), -lin, 0.01 * lin);
  EXPECT_EQ(a.x(), 0.0);
  EXPECT_GT(a.z(), 0.0);
}

TEST_F(TorqueSigns, Rotors1And3GivePositiveYaw) {
  const Eigen::Vector3d a = domega({0, 2});
  // Two rotors, each 2 k_d w dw.
  const double lin = 2 * 2 * m.k_drag * w * kDw / m.inertia_kgm2.z();
  EXPECT_GT(a.z(), 0.0);
  EXPECT_NEAR(a.z(), lin, 0.01 * lin);
  EXPECT_EQ(a.x(), 0.0);
  EXPECT_EQ(a.y(), 0.0);  // opposite rotors: pitch torques cancel
}

// The integrated attitude turns the right way: with rotor 2 (+y, left) fast the left side rises,
// i.e. the body y axis gains a +z world component; with rotor 1 (front) fast the nose rises.
TEST_F(TorqueSigns, IntegratedAttitudeFollowsTheTorque) {
  fm::RigidBodyPlant roll(m);
  roll.state().position_m.z() = 1.0;
  auto cmd = uniform(w);
  cmd[1] += 5.0;
  roll.state().rotor_radps = cmd;
  run(roll, 0.1, cmd);
  EXPECT_GT((roll.state().attitude * Eigen::Vector3d::UnitY()).z(), 0.0);

  fm::RigidBodyPlant pitch(m);
  pitch.state().position_m.z() = 1.0;
  cmd = uniform(w);
  cmd[0] += 5.0;
  pitch.state().rotor_radps = cmd;
  run(pitch, 0.1, cmd);
  EXPECT_GT((pitch.state().attitude * Eigen::Vector3d::UnitX()).z(), 0.0);
}

// Motor dynamics are first order with motor_time_constant_s: after one time constant the rotor
// has covered 1 - 1/e of a step.
TEST(RigidBody, MotorLagIsFirstOrder) {
  const fm::VehicleModel m;
  fm::RigidBodyPlant p(m);
  p.state().position_m.z() = 5.0;
  run(p, m.motor_time_constant_s, uniform(500.0));
  EXPECT_NEAR(p.state().rotor_radps[0], 500.0 * (1.0 - std::exp(-1.0)), 1e-3);
}

// Torque-free rotation about a non-principal axis of an asymmetric body (the tumbling case, where
// the gyroscopic term w x Jw matters): rotational kinetic energy and the world-frame angular
// momentum vector R J w are invariants. Gravity acts, but through the centre of mass.
TEST(RigidBody, TorqueFreeRotationConservesEnergyAndMomentum) {
  fm::VehicleModel m;
  m.inertia_kgm2 = {0.01, 0.02, 0.035};
  fm::RigidBodyPlant p(m);
  p.state().position_m = {0.0, 0.0, 1000.0};  // 10 s of free fall is 490 m: no ground contact
  p.state().omega_radps = {1.0, 2.0, 3.0};
  const auto energy = [&] {
    const Eigen::Vector3d& w = p.state().omega_radps;
    return 0.5 * w.dot(m.inertia_kgm2.cwiseProduct(w));
  };
  const auto momentum = [&] {
    return Eigen::Vector3d(p.state().attitude * m.inertia_kgm2.cwiseProduct(p.state().omega_radps));
  };
  const double e0 = energy();
  const Eigen::Vector3d h0 = momentum();
  const Eigen::Vector3d w0 = p.state().omega_radps;
  run(p, 10.0, uniform(0.0));
  ASSERT_FALSE(p.landed());
  EXPECT_NEAR(energy(), e0, 1e-6 * e0);
  EXPECT_LT((momentum() - h0).norm(), 1e-6 * h0.norm());
  // Not a trivial pass: the body-frame rates did change (the body tumbles).
  EXPECT_GT((p.state().omega_radps - w0).norm(), 0.1);
}

// Ballistic flight: KE + PE is conserved, horizontal velocity is constant.
TEST(RigidBody, BallisticFlightConservesMechanicalEnergy) {
  const fm::VehicleModel m;
  fm::RigidBodyPlant p(m);
  p.state().position_m = {0.0, 0.0, 1000.0};
  p.state().velocity_mps = {3.0, -2.0, 5.0};
  const auto energy = [&] {
    return 0.5 * m.mass_kg * p.state().velocity_mps.squaredNorm() +
           m.mass_kg * m.gravity_mps2 * p.state().position_m.z();
  };
  const double e0 = energy();
  run(p, 10.0, uniform(0.0));
  EXPECT_NEAR(energy(), e0, 1e-9 * e0);
  EXPECT_NEAR(p.state().position_m.x(), 30.0, 1e-9);
  EXPECT_NEAR(p.state().position_m.y(), -20.0, 1e-9);
  EXPECT_NEAR(p.state().velocity_mps.x(), 3.0, 1e-12);
}

// Commands are clamped to the speed range, and non-finite commands stop the rotor.
TEST(RigidBody, CommandsAreClampedAndNonFiniteStops) {
  const fm::VehicleModel m;
  fm::RigidBodyPlant p(m);
  p.state().position_m.z() = 100.0;
  auto cmd = uniform(2.0 * m.rotor_speed_max_radps);
  cmd[1] = std::nan("");
  run(p, 1.0, cmd);  // 50 time constants: settled
  EXPECT_NEAR(p.state().rotor_radps[0], m.rotor_speed_max_radps, 1e-6);
  EXPECT_NEAR(p.state().rotor_radps[1], 0.0, 1e-6);
  for (const auto& v : {p.state().position_m, p.state().velocity_mps, p.state().omega_radps})
    EXPECT_TRUE(v.allFinite());
}

}  // namespace
