// The MCAP path of flight-fit: a synthetic flight written with the recorder's topics and types
// reads back sample for sample, and the diagnosis of the file names the effect. Written as real
// time writes it (each stream on its own jittered clock, no steps to pair), it is joined on time
// and diagnosed the same; with a long hole in its commands it is refused, saying why.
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
