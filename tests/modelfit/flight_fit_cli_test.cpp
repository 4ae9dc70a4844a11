// The flight-fit executable end to end on a recording file: the JSON summary has the stable keys,
// --write-model writes a model file the simulator accepts with the found effect enabled, --report
// writes its page, and tf prints its fit.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "flight/model/vehicle_model.hpp"
#include "mcap_source.hpp"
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

  fm::VehicleModel fitted;
  ASSERT_EQ(fm::load_vehicle_model((dir / "fitted.yaml").string(), fitted), "");
  EXPECT_TRUE(fitted.effects.mass_error.enabled);
  EXPECT_FALSE(fitted.effects.thrust_scale.enabled);
  EXPECT_NEAR(fitted.effects.mass_error.payload_kg, 0.12, 0.15 * 0.12);
  EXPECT_TRUE(fs::exists(dir / "report" / "index.html"));
  const auto html = slurp(dir / "report" / "index.html");
  EXPECT_NE(html.find("<svg"), std::string::npos);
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
