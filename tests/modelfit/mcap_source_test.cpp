// The MCAP path of flight-fit: a synthetic flight written with the recorder's topics and types
// reads back sample for sample, and the diagnosis of the file names the effect. Written as real
// time writes it (each stream on its own jittered clock, no steps to pair), it is joined on time
// and diagnosed the same; with a long hole in its commands it is refused, saying why. The IMU's
// samples are read in both joins, and the force channel is then the accelerometer's.
#include "mcap_source.hpp"

#include <filesystem>

#include <gtest/gtest.h>
#include <unistd.h>

#include "diagnose.hpp"
#include "realtime_mcap.hpp"
#include "synthetic_flight.hpp"

namespace fm = flight::model;
namespace mf = flight::modelfit;
using mf::test::RealTimeOptions;
using mf::test::write_realtime_mcap;

namespace {

std::string temp_mcap(const char* name) {
  return (std::filesystem::temp_directory_path() / ("flight-fit-" + std::to_string(getpid()) + "-" + name + ".mcap")).string();
}

mf::FlightLog thrust_scale_flight() {
  fm::VehicleModel truth;
  truth.effects.thrust_scale = {true, 0.88};
  mf::test::SyntheticOptions so;
  so.duration_s = 30.0;
  return mf::test::synthetic_flight(truth, so);
}

// The same effect, recorded with a biased IMU.
mf::FlightLog thrust_scale_imu_flight() {
  fm::VehicleModel truth;
  truth.effects.thrust_scale = {true, 0.88};
  mf::test::SyntheticOptions so;
  so.duration_s = 30.0;
  so.record_imu = true;
  so.accel_bias = {0.1, -0.05, 0.2};
  so.gyro_bias = {0.01, 0.0, -0.01};
  return mf::test::synthetic_flight(truth, so);
}

// Within the change of the recorded stream over a step either side of sample j.
double step_change(const std::vector<Eigen::Vector3d>& v, size_t j) {
  return std::max((v[j] - v[j - 1]).cwiseAbs().maxCoeff(), (v[j + 1] - v[j]).cwiseAbs().maxCoeff());
}

}  // namespace

TEST(McapSource, RoundTripAndDiagnosis) {
  const auto log = thrust_scale_flight();
  const auto path = temp_mcap("lockstep");
  ASSERT_EQ(mf::write_mcap(log, path), "");
  mf::FlightLog back;
  mf::SourceReport report;
  ASSERT_EQ(mf::load_mcap(path, {}, back, report), "");
  std::filesystem::remove(path);
  EXPECT_EQ(report.join, "step");
  EXPECT_GT(report.fraction(), 0.99);
  EXPECT_EQ(back.rotors, 4);
  ASSERT_EQ(back.size(), log.size());
  ASSERT_TRUE(back.has_speed());
  for (size_t k = 0; k < log.size(); k += 97) {
    EXPECT_NEAR(back.t[k], log.t[k], 1e-9);
    EXPECT_EQ((back.position[k] - log.position[k]).norm(), 0.0);
    EXPECT_EQ(back.command[k][2], log.command[k][2]);
    EXPECT_EQ(back.speed[k][1], log.speed[k][1]);
    EXPECT_EQ(back.airborne[k], log.airborne[k]);
  }
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(back, fm::VehicleModel{}, {}, d), "");
  ASSERT_EQ(d.effects.size(), 1u);
  EXPECT_EQ(d.effects[0].name, "thrust_scale");
  EXPECT_NEAR(d.effects[0].params.at("scale"), 0.88, 0.15 * 0.88);
}

TEST(McapSource, RealTimeIsJoinedOnTime) {
  const auto log = thrust_scale_flight();
  const auto path = temp_mcap("realtime");
  ASSERT_EQ(write_realtime_mcap(log, path, {}), "");
  mf::FlightLog back;
  mf::SourceReport report;
  ASSERT_EQ(mf::load_mcap(path, {}, back, report), "");
  std::filesystem::remove(path);
  EXPECT_EQ(report.join, "time");
  const double airborne = mf::airborne_seconds(log.t, log.airborne);
  EXPECT_NEAR(report.airborne_s, airborne, 0.05 * airborne);
  EXPECT_GE(report.fraction(), mf::kMinCoverage);
  EXPECT_GT(report.used_s, 0.9 * airborne);
  ASSERT_TRUE(back.has_speed());
  // Times start at the first state, not at the clock's zero.
  EXPECT_LT(back.t.front(), 1e-9);
  EXPECT_NEAR(back.t.back(), log.t.back(), 0.01);
  // The joined command of an interval is the one the plant held then: within the jitter of a
  // step, so within the change of one step.
  size_t checked = 0;
  for (size_t k = 100; k + 100 < back.size(); k += 101) {
    const size_t j = static_cast<size_t>(std::lround(back.t[k] / (log.t[1] - log.t[0])));
    const double change = std::abs(log.command[j][0] - log.command[j - 1][0]) + std::abs(log.command[j + 1][0] - log.command[j][0]);
    EXPECT_NEAR(back.command[k][0], log.command[j][0], change + 1e-6) << k;
    ++checked;
  }
  EXPECT_GT(checked, 50u);
  // The concealed effect comes out as it does from the lockstep recording.
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(back, fm::VehicleModel{}, {}, d), "");
  ASSERT_GE(d.effects.size(), 1u);
  EXPECT_EQ(d.effects[0].name, "thrust_scale");
  EXPECT_NEAR(d.effects[0].params.at("scale"), 0.88, 0.15 * 0.88);
}

TEST(McapSource, LongHoleInTheCommandsIsRefused) {
  RealTimeOptions o;
  o.hole_from_s = 10.0, o.hole_to_s = 18.0;
  const auto path = temp_mcap("hole");
  ASSERT_EQ(write_realtime_mcap(thrust_scale_flight(), path, o), "");
  mf::FlightLog back;
  mf::SourceReport report;
  const std::string e = mf::load_mcap(path, {}, back, report);
  std::filesystem::remove(path);
  EXPECT_LT(report.fraction(), mf::kMinCoverage);
  EXPECT_NEAR(report.airborne_s - report.used_s, 8.0, 0.5);
  EXPECT_NE(e.find("can be used, at least 80 %"), std::string::npos) << e;
  EXPECT_NE(e.find("no fresh actuator command"), std::string::npos) << e;
  EXPECT_NE(e.find("from t = 10.0"), std::string::npos) << e;
}

TEST(McapSource, ImuSamplesAreReadInBothJoins) {
  const auto log = thrust_scale_imu_flight();
  mf::McapSourceOptions with_imu;
  with_imu.imu = mf::McapSourceOptions::Imu::on;
  const auto path = temp_mcap("imu-lockstep");
  ASSERT_EQ(mf::write_mcap(log, path), "");
  mf::FlightLog back, truth_only;
  mf::SourceReport report;
  ASSERT_EQ(mf::load_mcap(path, with_imu, back, report), "");
  // The simulator's truth is exact: the IMU is read from it only when asked.
  ASSERT_EQ(mf::load_mcap(path, {}, truth_only), "");
  std::filesystem::remove(path);
  EXPECT_EQ(report.join, "step");
  EXPECT_TRUE(truth_only.accel.empty());
  ASSERT_EQ(back.size(), log.size());
  ASSERT_EQ(back.accel.size(), back.size());
  ASSERT_EQ(back.gyro.size(), back.size());
  for (size_t k = 0; k < log.size(); k += 97) {
    EXPECT_EQ(back.accel[k], log.accel[k]) << k;
    EXPECT_EQ(back.gyro[k], log.gyro[k]) << k;
  }
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(back, fm::VehicleModel{}, {}, d), "");
  EXPECT_EQ(d.sources.force, "accelerometer");
  ASSERT_EQ(d.effects.size(), 1u);
  EXPECT_EQ(d.effects[0].name, "thrust_scale");
  EXPECT_NEAR(d.effects[0].params.at("scale"), 0.88, 0.05 * 0.88);

  // Real time: each state gets the sample nearest to it.
  const auto rt_path = temp_mcap("imu-realtime");
  ASSERT_EQ(write_realtime_mcap(log, rt_path, {}), "");
  mf::FlightLog rt;
  ASSERT_EQ(mf::load_mcap(rt_path, with_imu, rt, report), "");
  std::filesystem::remove(rt_path);
  EXPECT_EQ(report.join, "time");
  EXPECT_GT(report.used_s, 0.9 * mf::airborne_seconds(log.t, log.airborne));
  ASSERT_EQ(rt.accel.size(), rt.size());
  const double step = log.t[1] - log.t[0];
  size_t checked = 0;
  for (size_t k = 100; k + 100 < rt.size(); k += 101) {
    const size_t j = static_cast<size_t>(std::lround(rt.t[k] / step));
    EXPECT_LE((rt.accel[k] - log.accel[j]).cwiseAbs().maxCoeff(), step_change(log.accel, j) + 1e-9) << k;
    EXPECT_LE((rt.gyro[k] - log.gyro[j]).cwiseAbs().maxCoeff(), step_change(log.gyro, j) + 1e-9) << k;
    ++checked;
  }
  EXPECT_GT(checked, 50u);
  mf::Diagnosis d_rt;
  ASSERT_EQ(mf::diagnose(rt, fm::VehicleModel{}, {}, d_rt), "");
  EXPECT_EQ(d_rt.sources.force, "accelerometer");
  ASSERT_GE(d_rt.effects.size(), 1u);
  EXPECT_EQ(d_rt.effects[0].name, "thrust_scale");
  EXPECT_NEAR(d_rt.effects[0].params.at("scale"), 0.88, 0.05 * 0.88);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(d_rt.sources.accel_bias.value[a], d.sources.accel_bias.value[a], 0.01) << a;
}
