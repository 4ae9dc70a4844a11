// Experiment 4 (bench/net/formation_speed.sh) asserted in lockstep: three vehicles 2 m apart in
// a line along y (flight-sitl --vehicles 3), the master following a sinusoidal y reference and
// the followers its relayed position plus their offsets. Slowly, the formation keeps its spacing
// (no pair closer than the safety distance); fast, it does not. Also: every vehicle flew from
// its own start (the namespaces kept the three stacks apart) and none crashed.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.hpp"

namespace fs = std::filesystem;

namespace {
constexpr double kSafety_m = 1.5;  // the safety distance of the experiment (docs/networking.md, "Several vehicles")

struct Flight {
  int code;
  nlohmann::json summary;
  std::string out;
};

Flight fly_formation(double peak_speed_mps) {
  const std::string tag = std::to_string(static_cast<int>(std::lround(peak_speed_mps * 100)));
  const fs::path dir = fs::temp_directory_path() / ("flight-formation-" + std::to_string(getpid()) + "-" + tag);
  fs::create_directories(dir);
  const double amplitude = 1.0, period = 2 * M_PI * amplitude / peak_speed_mps;
  const std::vector<std::string> argv = {
      FLIGHT_BINARY_DIR "/bin/flight-sitl", "--lockstep", "--quiet", "--seed", "3", "--controller", "lqr",
      "--vehicles", "3", "--spacing", "2", "--safety-distance", std::to_string(kSafety_m),
      "--mission", FLIGHT_SOURCE_DIR "/deploy/missions/follow_start.yaml", "--follow", "--ground-pattern", "sine",
      "--ground-speed", "0", "--ground-amplitude", std::to_string(amplitude), "--ground-period", std::to_string(period),
      "--formation-link", FLIGHT_SOURCE_DIR "/deploy/links/formation.yaml", "--duration", std::to_string(4.0 + 1.5 * period),
      "--run-dir", dir.string(), "--json", (dir / "summary.json").string(), "--timeout", "400"};
  const auto r = flight::test::run(argv, (dir / "out.txt").string());
  Flight f{r.code, {}, flight::test::slurp((dir / "out.txt").string())};
  std::ifstream j(dir / "summary.json");
  if (j) f.summary = nlohmann::json::parse(j, nullptr, false);
  fs::remove_all(dir);
  return f;
}

void expect_three_flew(const Flight& f) {
  ASSERT_TRUE(f.summary.is_object()) << f.out;
  ASSERT_TRUE(f.summary.contains("formation")) << f.out;
  const auto& v = f.summary["formation"]["vehicles"];
  ASSERT_EQ(v.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    std::string name = "v";
    name += std::to_string(i);
    EXPECT_EQ(v[i]["name"].get<std::string>(), name);
    EXPECT_FALSE(v[i]["crashed"].get<bool>()) << f.out;
    EXPECT_NEAR(v[i]["start_m"][1].get<double>(), 2.0 * i, 1e-6);
    EXPECT_GT(v[i]["truth_samples"].get<int>(), 1000);
  }
}
}  // namespace

// SLOW_SPEED and FAST_SPEED: clearly below and clearly above the speed the bench finds.
TEST(Formation, SlowKeepsTheSafetyDistance) {
  const Flight f = fly_formation(FORMATION_SLOW_MPS);
  ASSERT_EQ(f.code, 0) << f.out;
  expect_three_flew(f);
  const auto& fm = f.summary["formation"];
  EXPECT_FALSE(fm["violation"].get<bool>()) << f.out;
  EXPECT_GT(fm["min_separation_m"].get<double>(), kSafety_m) << f.out;
}

TEST(Formation, FastComesCloserThanTheSafetyDistance) {
  const Flight f = fly_formation(FORMATION_FAST_MPS);
  expect_three_flew(f);
  const auto& fm = f.summary["formation"];
  EXPECT_TRUE(fm["violation"].get<bool>()) << f.out;
  EXPECT_LT(fm["min_separation_m"].get<double>(), kSafety_m) << f.out;
  EXPECT_GT(fm["below_safety_s"].get<double>(), 0.0);
}
