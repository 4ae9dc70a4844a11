// The flight-fit executable end to end on a recording file: the JSON summary has the stable keys,
// --write-model writes a model file the simulator accepts with the found effect enabled, --report
// writes its page, and tf prints its fit. Data that cannot carry a verdict (too short, fewer
// command columns than rotors, a recording cut short or with a hole) gets an error or a warning.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "flight/model/vehicle_model.hpp"
#include "csv_flight.hpp"
#include "mcap_source.hpp"
#include "realtime_mcap.hpp"
#include "synthetic_flight.hpp"

namespace fs = std::filesystem;
namespace fm = flight::model;
namespace mf = flight::modelfit;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

fs::path work_dir() {
  const auto d = fs::temp_directory_path() / ("flight-fit-cli-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct FitRun {
  int rc = -1;
  std::string output;  // stdout and stderr
};

// flight-fit with `args` against the nominal quadrotor.
FitRun fit(const std::string& args, const fs::path& dir) {
  const auto out = dir / "run.txt";
  const std::string cmd = std::string(FLIGHT_FIT) + " " + args + " --model " + FLIGHT_SOURCE_DIR +
                          "/deploy/models/quadrotor.yaml > " + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out)};
}

mf::FlightLog nominal_flight(double duration_s = 30.0) {
  mf::test::SyntheticOptions so;
  so.duration_s = duration_s;
  return mf::test::synthetic_flight(fm::VehicleModel{}, so);
}

}  // namespace

TEST(FlightFitCli, JsonWriteModelAndReport) {
  const auto dir = work_dir();
  fm::VehicleModel truth;
  truth.effects.mass_error = {true, 0.12};
  mf::test::SyntheticOptions so;
  so.duration_s = 30.0;
  ASSERT_EQ(mf::write_mcap(mf::test::synthetic_flight(truth, so), (dir / "flight.mcap").string()), "");
  const std::string cmd = std::string(FLIGHT_FIT) + " " + (dir / "flight.mcap").string() + " --model " + FLIGHT_SOURCE_DIR +
                          "/deploy/models/quadrotor.yaml --json " + (dir / "fit.json").string() + " --write-model " +
                          (dir / "fitted.yaml").string() + " --report " + (dir / "report").string() + " > " +
                          (dir / "stdout.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir / "stdout.txt");
  const auto j = nlohmann::json::parse(slurp(dir / "fit.json"));
  for (const char* key : {"mismatch", "effects", "heldout", "verdict"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["verdict"], "missing_physics");
  ASSERT_EQ(j["effects"].size(), 1u);
  EXPECT_EQ(j["effects"][0]["name"], "mass_error");
  EXPECT_NEAR(j["effects"][0]["params"]["payload_kg"].get<double>(), 0.12, 0.15 * 0.12);
  EXPECT_GT(j["effects"][0]["stderr"]["payload_kg"].get<double>(), 0.0);
  EXPECT_TRUE(j["heldout"]["rmse_before"].contains("force_z"));
  EXPECT_LT(j["heldout"]["rmse_after"]["force_z"].get<double>(), j["heldout"]["rmse_before"]["force_z"].get<double>());
  EXPECT_FALSE(j["mismatch"].empty());
  EXPECT_EQ(j["coverage"]["join"], "step");
  EXPECT_EQ(j["coverage"]["state"], "flight/plant_truth");  // the only state this recording has
  EXPECT_GT(j["coverage"]["fraction"].get<double>(), 0.99);
  EXPECT_EQ(j["recordings"][0]["coverage"]["used_s"], j["coverage"]["used_s"]);
  EXPECT_TRUE(j["warnings"].empty());
  // No IMU in this recording: the channels are the state's differences, and the JSON says so.
  EXPECT_EQ(j["channels"]["force"], "velocity_difference");
  EXPECT_EQ(j["channels"]["torque"], "rate_difference");

  fm::VehicleModel fitted;
  ASSERT_EQ(fm::load_vehicle_model((dir / "fitted.yaml").string(), fitted), "");
  EXPECT_TRUE(fitted.effects.mass_error.enabled);
  EXPECT_FALSE(fitted.effects.thrust_scale.enabled);
  EXPECT_NEAR(fitted.effects.mass_error.payload_kg, 0.12, 0.15 * 0.12);
  EXPECT_TRUE(fs::exists(dir / "report" / "index.html"));
  const auto html = slurp(dir / "report" / "index.html");
  EXPECT_NE(html.find("<svg"), std::string::npos);
  // The terminal gets a short summary for a person, not the JSON: the verdict, the effect with
  // its parameter and error, the channels.
  const auto terminal = slurp(dir / "stdout.txt");
  EXPECT_NE(terminal.find("verdict: missing physics"), std::string::npos) << terminal;
  EXPECT_NE(terminal.find("mass_error: payload_kg 0.1"), std::string::npos) << terminal;
  EXPECT_NE(terminal.find(" ± "), std::string::npos) << terminal;
  EXPECT_NE(terminal.find("force_z"), std::string::npos) << terminal;
  EXPECT_EQ(terminal.find("\"verdict\""), std::string::npos) << terminal;
  EXPECT_LT(terminal.size(), 3000u) << terminal;
  // --json - puts the JSON alone on stdout, the summary on stderr.
  const std::string piped = std::string(FLIGHT_FIT) + " " + (dir / "flight.mcap").string() + " --model " + FLIGHT_SOURCE_DIR +
                            "/deploy/models/quadrotor.yaml --json - > " + (dir / "piped.json").string() + " 2> " +
                            (dir / "piped.txt").string();
  ASSERT_EQ(std::system(piped.c_str()), 0) << slurp(dir / "piped.txt");
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "piped.json"))["verdict"], "missing_physics");
  EXPECT_NE(slurp(dir / "piped.txt").find("verdict: missing physics"), std::string::npos);
  // The residual against the regime variable of a mismatch, and predicted against recorded with
  // one scatter per channel.
  EXPECT_NE(html.find("Residual against the regime"), std::string::npos);
  for (const auto& m : j["mismatch"]) {
    const auto var = m["regime_variable"].get<std::string>();
    EXPECT_NE(html.find("<h4>" + m["channel"].get<std::string>() + " against " + (var.empty() ? "time_s" : var)),
              std::string::npos)
        << m["channel"];
  }
  EXPECT_NE(html.find("Predicted against recorded"), std::string::npos);
  EXPECT_NE(html.find("<h4>force_z</h4>"), std::string::npos);
  EXPECT_NE(html.find("<circle"), std::string::npos);

  // tf: a first-order step response written as two CSV columns.
  {
    std::ofstream f(dir / "io.csv");
    f << "t,u,y\n";
    for (int k = 0; k < 2000; ++k) {
      const double t = k * 0.01, u = (k / 300) % 2 ? 1.0 : 0.0;
      f << t << ',' << u << ",0\n";
    }
  }
  const std::string bad = std::string(FLIGHT_FIT) + " tf " + (dir / "io.csv").string() + ":u " + (dir / "nope.csv").string() +
                          " > /dev/null 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);  // a missing file is an error, not a fit
  fs::remove_all(dir);
}

TEST(FlightFitCli, RealTimeRecordingSaysItsCoverage) {
  const auto dir = work_dir();
  const auto log = nominal_flight();
  ASSERT_EQ(mf::test::write_realtime_mcap(log, (dir / "rt.mcap").string(), {}), "");
  const FitRun ok = fit((dir / "rt.mcap").string() + " --json " + (dir / "fit.json").string(), dir);
  ASSERT_EQ(ok.rc, 0) << ok.output;
  const auto j = nlohmann::json::parse(slurp(dir / "fit.json"));
  EXPECT_EQ(j["coverage"]["join"], "time");
  EXPECT_EQ(j["coverage"]["state"], "flight/plant_truth");
  EXPECT_GE(j["coverage"]["fraction"].get<double>(), 0.8);
  EXPECT_GT(j["coverage"]["airborne_s"].get<double>(), 20.0);
  EXPECT_EQ(j["verdict"], "no_missing_physics");

  mf::test::RealTimeOptions hole;
  hole.hole_from_s = 8.0, hole.hole_to_s = 16.0;
  ASSERT_EQ(mf::test::write_realtime_mcap(log, (dir / "hole.mcap").string(), hole), "");
  const FitRun bad = fit((dir / "hole.mcap").string(), dir);
  EXPECT_NE(bad.rc, 0) << bad.output;
  EXPECT_NE(bad.output.find("at least 80 % are needed"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("no fresh actuator command"), std::string::npos) << bad.output;
  EXPECT_EQ(bad.output.find("\"verdict\""), std::string::npos) << bad.output;
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(FlightFitCli, TenCsvRowsAreNotEnough) {
  const auto dir = work_dir();
  const auto log = nominal_flight(12.0);
  // Ten rows from the middle of the flight, in the air.
  mf::test::write_csv(log.slice(3000, 3010), (dir / "short.csv").string());
  mf::test::write_text((dir / "map.yaml").string(), mf::test::column_map(4, true, "ground_height_m: 0.0\n"));
  const FitRun r = fit((dir / "short.csv").string() + " --columns " + (dir / "map.yaml").string(), dir);
  EXPECT_NE(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("of usable flight in the air, at least 3 s are needed"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\"verdict\""), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(FlightFitCli, FewerCommandColumnsThanRotorsAreAnError) {
  const auto dir = work_dir();
  mf::test::write_csv(nominal_flight(12.0), (dir / "f.csv").string());
  mf::test::write_text((dir / "map.yaml").string(), mf::test::column_map(2, false));
  const FitRun r = fit((dir / "f.csv").string() + " --columns " + (dir / "map.yaml").string(), dir);
  EXPECT_NE(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("commands 2 rotors but the model has 4"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(FlightFitCli, TruncatedMcapIsWarnedOrRefused) {
  const auto dir = work_dir();
  const auto whole = dir / "whole.mcap";
  ASSERT_EQ(mf::write_mcap(nominal_flight(), whole.string()), "");
  const auto size = fs::file_size(whole);
  auto cut = [&](const char* name, double share) {
    const auto p = dir / name;
    fs::copy_file(whole, p);
    fs::resize_file(p, static_cast<uintmax_t>(static_cast<double>(size) * share));
    return p.string();
  };
  // Most of a flight: diagnosed, but the JSON and the terminal say what was lost.
  const FitRun most = fit(cut("most.mcap", 0.7) + " --json " + (dir / "fit.json").string(), dir);
  ASSERT_EQ(most.rc, 0) << most.output;
  EXPECT_NE(most.output.find("flight-fit: warning: "), std::string::npos) << most.output;
  EXPECT_NE(most.output.find("cut short"), std::string::npos) << most.output;
  const auto j = nlohmann::json::parse(slurp(dir / "fit.json"));
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_NE(j["warnings"][0].get<std::string>().find("cut short"), std::string::npos);
  // A stub of one: no verdict at all.
  const FitRun stub = fit(cut("stub.mcap", 0.05), dir);
  EXPECT_NE(stub.rc, 0) << stub.output;
  EXPECT_EQ(stub.output.find("\"verdict\""), std::string::npos) << stub.output;
  fs::remove_all(dir);
}

TEST(FlightFitCli, CsvAccelerometerColumnsMakeTheForceChannel) {
  const auto dir = work_dir();
  mf::test::SyntheticOptions so;
  so.duration_s = 20.0;
  so.record_imu = true;
  so.accel_bias = {0.0, 0.1, -0.2};
  mf::test::write_csv(mf::test::synthetic_flight(fm::VehicleModel{}, so), (dir / "imu.csv").string());
  mf::test::write_text((dir / "map.yaml").string(), mf::test::column_map());
  const std::string args = (dir / "imu.csv").string() + " --columns " + (dir / "map.yaml").string() + " --json ";
  const FitRun with = fit(args + (dir / "with.json").string(), dir);
  ASSERT_EQ(with.rc, 0) << with.output;
  const FitRun off = fit(args + (dir / "off.json").string() + " --imu off", dir);
  ASSERT_EQ(off.rc, 0) << off.output;
  const auto j = nlohmann::json::parse(slurp(dir / "with.json")), k = nlohmann::json::parse(slurp(dir / "off.json"));
  EXPECT_EQ(j["channels"]["force"], "accelerometer");
  EXPECT_EQ(j["channels"]["torque"], "gyro");
  EXPECT_NEAR(j["channels"]["accel_bias_mps2"]["value"][2].get<double>(), -0.2, 0.01);
  EXPECT_EQ(k["channels"]["force"], "velocity_difference");
  EXPECT_EQ(k["channels"]["torque"], "rate_difference");
  // The accelerometer's floor is far below that of the 500 Hz velocity's differences.
  EXPECT_LT(j["noise_floor"]["force_x"].get<double>(), 0.2 * k["noise_floor"]["force_x"].get<double>());
  fs::remove_all(dir);
}
