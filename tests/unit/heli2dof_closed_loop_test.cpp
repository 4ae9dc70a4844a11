// Seed 002's control structure on the nonlinear 2-DOF helicopter, in process: the static
// decoupler of eq. 15-16 from Table I's linear model, and the LPF-PID loops (eq. 19-20) following
// deploy/missions/heli2dof_steps.yaml (pitch and yaw steps, a pitch pulse disturbance).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "flight/control/heli2dof_lpf_pid.hpp"
#include "flight/control/step_metrics.hpp"
#include "flight/mission/attitude_steps.hpp"
#include "flight/model/heli2dof.hpp"

namespace fc = flight::control;
namespace fm = flight::model;

namespace {

Eigen::Matrix2d rate_rows(const fm::Heli2DofLinear& l) { return l.B.bottomRows<2>(); }

TEST(Heli2DofDecoupling, StaticDecouplerFromTableI) {
  const fm::Heli2DofModel m;
  const fm::Heli2DofLinear l = fm::linearise_heli2dof(m);
  const fc::Heli2DofDecoupler d = fc::static_decoupler(rate_rows(l));
  EXPECT_NEAR(d.gp, -0.006 / 0.204, 1e-12);  // -Kp2/Kp1: the common 1/(Jp + m l^2) cancels
  EXPECT_NEAR(d.gy, -0.021 / 0.072, 1e-12);  // -Ky1/Ky2
  const fc::DecoupledPlants p = fc::decoupled_plants(l.A(2, 2), l.A(3, 3), rate_rows(l), d);
  // Pitch 2.3521/(s(s + 9.304)), yaw 0.78455/(s(s + 3.4951)) (decoupled_from_table).
  EXPECT_NEAR(p.pitch.gain, 2.3521, 1e-4);
  EXPECT_NEAR(p.pitch.pole, -9.3040, 1e-4);
  EXPECT_NEAR(p.yaw.gain, 0.78455, 1e-5);
  EXPECT_NEAR(p.yaw.pole, -3.4951, 1e-4);
}

// On the linear model the decoupled inputs really move one axis each.
TEST(Heli2DofDecoupling, EachDecoupledInputMovesOneAxis) {
  const fm::Heli2DofLinear l = fm::linearise_heli2dof(fm::Heli2DofModel{});
  const fc::Heli2DofDecoupler d = fc::static_decoupler(rate_rows(l));
  Eigen::Matrix2d mix;
  mix << 1.0, d.gp, d.gy, 1.0;
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    const Eigen::Vector2d v = Eigen::Vector2d::Unit(axis);
    for (int k = 0; k < 2000; ++k) x += 0.001 * (l.A * x + l.B * (mix * v));
    EXPECT_GT(std::abs(x[axis]), 0.1) << axis;
    EXPECT_NEAR(x[1 - axis], 0.0, 1e-12) << axis;
    // Without the decoupler the same input moves the other axis too.
    Eigen::Vector4d y = Eigen::Vector4d::Zero();
    for (int k = 0; k < 2000; ++k) y += 0.001 * (l.A * y + l.B * v);
    EXPECT_GT(std::abs(y[1 - axis]), 1e-3) << axis;
  }
}

struct HeliRun {
  std::vector<double> pitch, yaw;  // sampled every period
  double max_volts = 0.0;
  double pitch_during_yaw_step = 0.0;  // largest |pitch - 0.2| after the yaw step
};

// Ours, not the paper's (its gains are for its models (17)-(18), not Table I's, see papers).
fc::LpfPidGains pitch_gains() { return fc::heli2dof_table1_pitch_gains(); }
fc::LpfPidGains yaw_gains() { return fc::heli2dof_table1_yaw_gains(); }

HeliRun fly(const flight::mission::AttitudeSteps& steps, double period, int substeps) {
  const fm::Heli2DofModel m;
  const fm::Heli2DofLinear l = fm::linearise_heli2dof(m);
  fc::Heli2DofLpfPid c(pitch_gains(), yaw_gains(), fc::static_decoupler(rate_rows(l)), l.trim_v, period);
  fm::Heli2DofPlant plant(m);
  HeliRun r;
  const int n = static_cast<int>(std::lround(steps.duration_s() / period));
  for (int k = 0; k < n; ++k) {
    const double t = k * period;
    const auto ref = steps.at(t);
    const auto& x = plant.state();
    const Eigen::Vector2d u = c.update(ref.pitch_rad, ref.yaw_rad, x[0], x[1]);
    r.max_volts = std::max(r.max_volts, u.cwiseAbs().maxCoeff());
    const auto dist = steps.disturbance(t);
    for (int i = 0; i < substeps; ++i) plant.step(period / substeps, u, Eigen::Vector2d(dist[0], dist[1]));
    r.pitch.push_back(plant.state()[0]);
    r.yaw.push_back(plant.state()[1]);
    if (t > 6.0) r.pitch_during_yaw_step = std::max(r.pitch_during_yaw_step, std::abs(plant.state()[0] - 0.2));
  }
  return r;
}

std::vector<double> window(const std::vector<double>& v, double from_s, double to_s, double period, double offset) {
  std::vector<double> w;
  for (size_t k = static_cast<size_t>(from_s / period); k < v.size() && k < static_cast<size_t>(to_s / period); ++k)
    w.push_back(v[k] - offset);
  return w;
}

TEST(Heli2DofClosedLoop, FollowsPitchAndYawStepsAndRejectsThePulse) {
  flight::mission::AttitudeSteps steps;
  ASSERT_EQ(flight::mission::AttitudeSteps::load(FLIGHT_SOURCE_DIR "/deploy/missions/heli2dof_steps.yaml", steps), "");
  const double period = 0.002;
  const HeliRun r = fly(steps, period, 4);
  // The pitch step (0.2 rad at 1 s) against gravity and the nonlinear terms.
  const auto pitch = fc::step_metrics(window(r.pitch, 1.0, 4.0, period, 0.0), period, 0.2);
  EXPECT_NEAR(pitch.final_value, 0.2, 0.002);
  EXPECT_LT(pitch.overshoot_pct, 25.0);
  EXPECT_TRUE(pitch.settled);
  EXPECT_LT(pitch.settling_s, 2.0);
  // The yaw step (0.5 rad at 6 s), with the pitch held: the decoupler keeps it within 1 cm rad.
  const auto yaw = fc::step_metrics(window(r.yaw, 6.0, 12.0, period, 0.0), period, 0.5);
  EXPECT_NEAR(yaw.final_value, 0.5, 0.005);
  EXPECT_LT(yaw.overshoot_pct, 25.0);
  EXPECT_TRUE(yaw.settled);
  EXPECT_LT(yaw.settling_s, 4.0);
  EXPECT_LT(r.pitch_during_yaw_step, 0.02);
  // The pulse at 4 s moves pitch, and pitch is back within 2 % of the step before the yaw step.
  const auto after = window(r.pitch, 4.0, 6.0, period, 0.0);
  double peak = 0.0;
  for (double p : after) peak = std::max(peak, std::abs(p - 0.2));
  EXPECT_GT(peak, 1e-3);
  EXPECT_NEAR(after.back(), 0.2, 0.004);
  EXPECT_LE(r.max_volts, 24.0);
  std::printf("pitch step: overshoot %.1f %%, rise %.3f s, settling %.3f s; yaw step: %.1f %%, %.3f s, %.3f s; "
              "pitch moved %.4f rad by the yaw step, %.4f rad by the pulse; max %.1f V\n",
              pitch.overshoot_pct, pitch.rise_s, pitch.settling_s, yaw.overshoot_pct, yaw.rise_s, yaw.settling_s,
              r.pitch_during_yaw_step, peak, r.max_volts);
}

TEST(Heli2DofClosedLoop, PresetContinuesTheAppliedVoltages) {
  const fm::Heli2DofModel m;
  const fm::Heli2DofLinear l = fm::linearise_heli2dof(m);
  fc::Heli2DofLpfPid c(pitch_gains(), yaw_gains(), fc::static_decoupler(rate_rows(l)), l.trim_v, 0.002);
  const Eigen::Vector2d applied(13.0, -2.0);
  c.preset(applied, 0.2, 0.1, 0.15, 0.05, 0.3, -0.1);
  const Eigen::Vector2d u = c.update(0.2, 0.1, 0.15, 0.05);
  EXPECT_NEAR(u[0], applied[0], 1e-9);
  EXPECT_NEAR(u[1], applied[1], 1e-9);
}

}  // namespace
