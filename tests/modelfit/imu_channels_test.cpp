// The force and rate channels from the IMU: with an accelerometer and a gyro in the recording the
// replay measures force and torque from them, with their biases estimated from kinematics and
// their noise in the noise floor; a concealed effect comes out at least as well as from the
// velocity's differences, and the JSON says which source each channel used. Without an IMU the
// channels are the state's differences, as before.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "diagnose.hpp"
#include "summary_json.hpp"
#include "synthetic_flight.hpp"

namespace fm = flight::model;
namespace mf = flight::modelfit;

namespace {

const Eigen::Vector3d kAccelBias(0.15, -0.10, 0.25);   // m/s^2: a poorly calibrated MEMS part
const Eigen::Vector3d kGyroBias(0.010, -0.020, 0.005);  // rad/s

mf::test::SyntheticOptions imu_options() {
  mf::test::SyntheticOptions so;
  so.duration_s = 36.0;
  so.record_imu = true;
  so.accel_bias = kAccelBias;
  so.gyro_bias = kGyroBias;
  return so;
}

mf::FlightLog without_imu(mf::FlightLog log) {
  log.accel.clear();
  log.gyro.clear();
  return log;
}

// Largest relative error of the named effect's parameters; infinity when it was not named.
double parameter_error(const mf::Diagnosis& d, const std::string& effect, const std::map<std::string, double>& truth) {
  for (const auto& e : d.effects) {
    if (e.name != effect) continue;
    double worst = 0.0;
    for (const auto& [k, v] : truth) worst = std::max(worst, std::abs(e.params.at(k) - v) / std::abs(v));
    return worst;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

TEST(ImuChannels, BiasesComeOutOfKinematics) {
  // Noisier velocity than the other synthetic tests (an estimator's): its noise must cancel in the
  // bias, not leak into it.
  auto so = imu_options();
  so.velocity_noise = 0.01;
  const auto log = mf::test::synthetic_flight(fm::VehicleModel{}, so);
  mf::Replay r;
  ASSERT_EQ(mf::make_replay(log, fm::VehicleModel{}, r), "");
  EXPECT_EQ(r.sources.force, "accelerometer");
  EXPECT_EQ(r.sources.torque, "gyro");
  for (int a = 0; a < 3; ++a) {
    std::printf("axis %d: accel bias %.5f (truth %.3f) +- %.5f m/s^2, gyro bias %.6f (truth %.3f) +- %.6f rad/s\n", a,
                r.sources.accel_bias.value[a], kAccelBias[a], r.sources.accel_bias.stderr_[a], r.sources.gyro_bias.value[a],
                kGyroBias[a], r.sources.gyro_bias.stderr_[a]);
    EXPECT_NEAR(r.sources.accel_bias.value[a], kAccelBias[a], 0.01) << a;
    EXPECT_NEAR(r.sources.gyro_bias.value[a], kGyroBias[a], 0.001) << a;
    // The stated error is an error: finite, and no larger than the tolerance above.
    EXPECT_LT(r.sources.accel_bias.stderr_[a], 0.01) << a;
    EXPECT_LT(r.sources.gyro_bias.stderr_[a], 0.001) << a;
  }
  EXPECT_GT(r.sources.accel_bias.span_s, 25.0);
}

TEST(ImuChannels, NoiseFloorCountsTheSensorsNoise) {
  // Commands drive the motor model (no speed noise in the force), so what is left of the nominal
  // residual is the accelerometer's noise.
  auto so = imu_options();
  so.record_speeds = false;
  so.speed_noise = 0.0;
  const auto log = mf::test::synthetic_flight(fm::VehicleModel{}, so);
  mf::Replay imu, vel;
  const fm::VehicleModel nominal;
  ASSERT_EQ(mf::make_replay(log, nominal, imu), "");
  const auto log_vel = without_imu(log);
  ASSERT_EQ(mf::make_replay(log_vel, nominal, vel), "");
  std::vector<double> res;
  mf::residual(imu, {}, res);
  const mf::Weights w_imu = mf::noise_floor(imu, res);
  mf::residual(vel, {}, res);
  const mf::Weights w_vel = mf::noise_floor(vel, res);
  for (int a = 0; a < 3; ++a) {
    // The force is m times the mean of two readings: sigma m / sqrt 2 per interval. Neighbouring
    // differences would have said sigma / sqrt 2 (29 % low).
    const double per_sample = w_imu.sigma[static_cast<size_t>(a)] * std::sqrt(2.0) / nominal.mass_kg;
    std::printf("force %d: floor %.4f N from the accelerometer (%.4f m/s^2 per sample, truth %.3f), %.4f N from velocity differences\n",
                a, w_imu.sigma[static_cast<size_t>(a)], per_sample, so.accel_noise, w_vel.sigma[static_cast<size_t>(a)]);
    EXPECT_NEAR(per_sample, so.accel_noise, (a < 2 ? 0.15 : 0.25) * so.accel_noise) << a;
    EXPECT_LT(w_imu.sigma[static_cast<size_t>(a)], 0.2 * w_vel.sigma[static_cast<size_t>(a)]) << a;
  }
}

// Quadratic drag (the figure at twice its size, up to 5.5 m/s): from the accelerometer, with its
// bias, it is named with parameters inside the error bars of the fit from the velocity's
// differences (when that names it at all), error bars far smaller, and a held-out improvement at
// least as large. The simulated accelerometer, like flight-sim's, reads the specific force of its
// last physics step (1 ms) turned by the attitude at its end: against an interval's mean that is
// about half a millisecond off, and with the attitude rates of a figure in phase with its velocity
// it passes for about 1.5 % less drag (with ten physics steps per sample, 0.3 %).
TEST(ImuChannels, DragFromTheAccelerometerAtLeastAsWellAsFromVelocity) {
  fm::VehicleModel truth;
  truth.effects.quadratic_drag = {true, 0.04, 0.04, 0.08, 1.225};
  const std::map<std::string, double> expected = {{"cd_area_x_m2", 0.04}, {"cd_area_y_m2", 0.04}, {"cd_area_z_m2", 0.08}};
  auto so = imu_options();
  so.speed_scale = 2.0;
  so.velocity_noise = 0.003;  // between the other tests' and an estimator's
  const auto log = mf::test::synthetic_flight(truth, so);
  mf::Diagnosis d_imu, d_vel;
  ASSERT_EQ(mf::diagnose(log, fm::VehicleModel{}, {}, d_imu), "");
  ASSERT_EQ(mf::diagnose(without_imu(log), fm::VehicleModel{}, {}, d_vel), "");
  const auto j_imu = mf::to_json(d_imu), j_vel = mf::to_json(d_vel);
  EXPECT_EQ(j_imu["channels"]["force"], "accelerometer");
  EXPECT_EQ(j_imu["channels"]["torque"], "gyro");
  EXPECT_EQ(j_vel["channels"]["force"], "velocity_difference");
  EXPECT_EQ(j_vel["channels"]["torque"], "rate_difference");
  EXPECT_FALSE(j_vel["channels"].contains("accel_bias_mps2"));
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(j_imu["channels"]["accel_bias_mps2"]["value"][static_cast<size_t>(a)].get<double>(), kAccelBias[a], 0.01) << a;
  const double e_imu = parameter_error(d_imu, "quadratic_drag", expected);
  const double e_vel = parameter_error(d_vel, "quadratic_drag", expected);
  for (const auto* d : {&d_imu, &d_vel}) {
    std::string named;
    for (const auto& e : d->effects) named += e.name + " ";
    for (const auto& e : d->effects)
      for (const auto& [k, v] : e.params) std::printf("  %s %s.%s = %.5g +- %.2g\n", d == &d_imu ? "imu" : "vel", e.name.c_str(), k.c_str(), v, e.stderr_.at(k));
    std::printf("%s: named [%s], improvement %.3f, force_z floor %.4f N\n", d == &d_imu ? "accelerometer" : "velocity differences",
                named.c_str(), d->improvement, d->noise_floor.at("force_z"));
  }
  std::printf("largest parameter error: %.3f from the accelerometer, %.3f from velocity differences\n", e_imu, e_vel);
  ASSERT_EQ(d_imu.effects.size(), 1u);
  EXPECT_EQ(d_imu.effects[0].name, "quadratic_drag");
  EXPECT_LT(e_imu, 0.05);
  EXPECT_GE(d_imu.improvement, 0.5);
  EXPECT_GE(d_imu.improvement, d_vel.improvement);
  const auto drag_of = [](const mf::Diagnosis& d) {
    return *std::find_if(d.effects.begin(), d.effects.end(), [](const mf::NamedEffect& e) { return e.name == "quadratic_drag"; });
  };
  if (std::isfinite(e_vel))
    for (const auto& [k, v] : expected) {
      const double se_vel = drag_of(d_vel).stderr_.at(k), se_imu = d_imu.effects[0].stderr_.at(k);
      EXPECT_LE(std::abs(d_imu.effects[0].params.at(k) - v), se_vel) << k;
      EXPECT_LT(se_imu, 0.2 * se_vel) << k;
    }
}

// The nominal plant with a biased IMU: the bias must not pass for thrust_scale or mass_error.
TEST(ImuChannels, BiasedAccelerometerOnTheNominalPlantFindsNothing) {
  for (const uint64_t seed : {3u, 4u}) {
    auto so = imu_options();
    so.seed = seed;
    const auto log = mf::test::synthetic_flight(fm::VehicleModel{}, so);
    mf::Diagnosis d;
    ASSERT_EQ(mf::diagnose(log, fm::VehicleModel{}, {}, d), "");
    std::string named;
    for (const auto& e : d.effects) named += e.name + " ";
    EXPECT_EQ(d.sources.force, "accelerometer");
    EXPECT_FALSE(d.missing_physics) << "seed " << seed << " named: " << named;
  }
}
