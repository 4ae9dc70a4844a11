// The CSV path of flight-fit is strict: a column map with an unknown key or a useless gain is
// refused, empty and non-numeric cells are missing (never 0), the optional IMU and battery
// columns are carried, and rotor-speed spikes are rejected, counted and interpolated.
#include "csv_source.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <unistd.h>

#include "csv_flight.hpp"
#include "rotor_spikes.hpp"
#include "synthetic_flight.hpp"

namespace fs = std::filesystem;
namespace fm = flight::model;
namespace mf = flight::modelfit;
using mf::test::column_map;
using mf::test::write_csv;
using mf::test::write_text;

namespace {

class CsvSource : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("flight-fit-csv-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    mf::test::SyntheticOptions so;
    so.duration_s = 12.0;
    so.step_hz = 200.0;
    log_ = mf::test::synthetic_flight(fm::VehicleModel{}, so);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  // Loads the log written with `edit` through the map `map`; the error, if any.
  std::string load(const std::string& map, mf::FlightLog& out, mf::SourceReport& report, const mf::test::CellEdit& edit = {}) {
    write_csv(log_, path("f.csv"), 0, edit);
    write_text(path("map.yaml"), map);
    return mf::load_csv(path("f.csv"), path("map.yaml"), out, report);
  }

  fs::path dir_;
  mf::FlightLog log_;
};

bool any_warning(const mf::SourceReport& r, const std::string& text) {
  for (const auto& w : r.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_F(CsvSource, ReadsEveryStreamIncludingTheOptionalOnes) {
  mf::FlightLog out;
  mf::SourceReport r;
  ASSERT_EQ(load(column_map(), out, r), "");
  ASSERT_EQ(out.size(), log_.size());
  EXPECT_EQ(out.rotors, 4);
  ASSERT_EQ(out.accel.size(), out.size());
  ASSERT_EQ(out.gyro.size(), out.size());
  ASSERT_EQ(out.battery_v.size(), out.size());
  EXPECT_NEAR(out.accel[0].norm(), 9.81, 1e-6);
  EXPECT_NEAR(out.gyro[200].x(), log_.omega[200].x(), 1e-9);
  EXPECT_NEAR(out.battery_v[0], 16.0, 1e-9);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(r.join, "rows");
  EXPECT_GT(r.fraction(), 0.99);

  // Slices and joins of several flights keep them, as long as every flight has them.
  const auto half = out.slice(0, out.size() / 2);
  EXPECT_EQ(half.accel.size(), half.size());
  EXPECT_EQ(half.battery_v.size(), half.size());
  const auto both = mf::join({out, half});
  EXPECT_EQ(both.gyro.size(), both.size());
  EXPECT_EQ(both.rotors, 4);
  const mf::FlightLog with_imu = out;

  ASSERT_EQ(load(column_map(4, false), out, r), "");
  EXPECT_TRUE(mf::join({with_imu, out}).accel.empty());
  EXPECT_TRUE(out.accel.empty());
  EXPECT_TRUE(out.gyro.empty());
  EXPECT_TRUE(out.battery_v.empty());
  EXPECT_FALSE(out.has_speed());
}

TEST_F(CsvSource, UnknownKeysAreRefusedByName) {
  mf::FlightLog out;
  mf::SourceReport r;
  const std::string e = load(column_map(4, true, "accelerometr: {columns: [ax, ay, az]}\n"), out, r);
  EXPECT_NE(e.find("unknown key 'accelerometr'"), std::string::npos) << e;
  std::string map = column_map();
  map.replace(map.find("gain: 1.0"), 9, "gian: 1.0");
  const std::string e2 = load(map, out, r);
  EXPECT_NE(e2.find("'commands' has an unknown key 'gian'"), std::string::npos) << e2;
}

TEST_F(CsvSource, UselessGainsAndScalesAreRefused) {
  mf::FlightLog out;
  mf::SourceReport r;
  for (const char* bad : {"gain: .nan", "gain: 0", "gain: .inf"}) {
    std::string map = column_map();
    map.replace(map.find("gain: 1.0"), 9, bad);
    const std::string e = load(map, out, r);
    EXPECT_NE(e.find("'commands.gain' must be a finite, non-zero number"), std::string::npos) << bad << ": " << e;
  }
  std::string map = column_map();
  map.replace(map.find("velocity: {columns: [vx, vy, vz]}"), 33, "velocity: {columns: [vx, vy, vz], scale: 0}");
  EXPECT_NE(load(map, out, r).find("'velocity.scale'"), std::string::npos);
}

TEST_F(CsvSource, EmptyAndNonNumericCellsAreMissingNotZero) {
  mf::FlightLog out;
  mf::SourceReport r;
  const std::string err = load(column_map(), out, r, [](size_t row, const std::string& col, std::string& text) {
    if ((row == 300 && col == "px") || (row == 400 && col == "vz") || (row == 500 && col == "m3")) text = row == 400 ? "n/a" : "";
    if (row == 600 && col == "pz") text = "1.5abc";  // a number followed by junk is not a number
    if (row == 700 && col == "ay") text = "n/a";
    if (row == 800 && col == "vbat") text = "";
  });
  ASSERT_EQ(err, "");
  // The four rows with a missing required value are gone, not read as zeros.
  EXPECT_EQ(out.size(), log_.size() - 4);
  for (const size_t row : {300, 400, 500, 600})
    EXPECT_EQ(std::count(out.t.begin(), out.t.end(), log_.t[row] - log_.t[0]), 0) << row;
  for (size_t k = 0; k < out.size(); ++k) ASSERT_NE(out.position[k].x(), 0.0) << k;
  EXPECT_TRUE(any_warning(r, "4 rows skipped")) << (r.warnings.empty() ? "" : r.warnings[0]);
  EXPECT_TRUE(any_warning(r, "2 samples of the accelerometer, gyro or battery voltage are missing"));
  size_t nan_accel = 0, nan_battery = 0;
  for (size_t k = 0; k < out.size(); ++k) nan_accel += !out.accel[k].allFinite(), nan_battery += std::isnan(out.battery_v[k]);
  EXPECT_EQ(nan_accel, 1u);
  EXPECT_EQ(nan_battery, 1u);
}

TEST_F(CsvSource, RotorSpeedSpikesAreRejectedAndCounted) {
  mf::FlightLog out;
  mf::SourceReport r;
  ASSERT_EQ(load(column_map(), out, r, [](size_t row, const std::string& col, std::string& text) {
              if (row == 1000 && col == "w2") text = "6e6";                       // beyond any rotor
              if (row == 1200 && col == "w1") text = std::to_string(std::stod(text) * 1.9);  // a lone jump
              if (row == 1400 && col == "w4") text = "";                           // missing
            }),
            "");
  ASSERT_EQ(out.size(), log_.size());
  EXPECT_TRUE(any_warning(r, "3 rotor-speed samples rejected")) << (r.warnings.empty() ? "" : r.warnings[0]);
  EXPECT_NEAR(out.speed[1000][1], log_.speed[1000][1], 20.0);
  EXPECT_NEAR(out.speed[1200][0], log_.speed[1200][0], 20.0);
  EXPECT_NEAR(out.speed[1400][3], log_.speed[1400][3], 20.0);
  // The plausible maximum can be told: below the flight's speeds, every sample is rejected.
  std::string map = column_map();
  map.replace(map.find("rotor_speeds: {columns: [w1, w2, w3, w4]}"), 41, "rotor_speeds: {columns: [w1, w2, w3, w4], max: 100}");
  ASSERT_EQ(load(map, out, r), "");
  EXPECT_TRUE(any_warning(r, "beyond 100 rad/s"));
  EXPECT_TRUE(any_warning(r, "rotor speeds are not used"));
  EXPECT_FALSE(out.has_speed());
}

TEST(RotorSpikes, AStepOfTheMotorIsKept) {
  std::vector<mf::Rotors> w(200);
  for (size_t k = 0; k < w.size(); ++k) w[k][0] = k < 100 ? 1500.0 : 2600.0;
  auto kept = w;
  EXPECT_EQ(mf::reject_rotor_spikes(kept, 1, mf::kDefaultMaxRotorSpeed_radps), 0u);
  EXPECT_EQ(kept[100][0], 2600.0);
  EXPECT_EQ(kept[99][0], 1500.0);
  w[50][0] = 6e6;
  w[150][0] = 400.0;
  EXPECT_EQ(mf::reject_rotor_spikes(w, 1, mf::kDefaultMaxRotorSpeed_radps), 2u);
  EXPECT_EQ(w[50][0], 1500.0);
  EXPECT_EQ(w[150][0], 2600.0);
}
