// The per-input failsafes in whole flights through every process (flight-sitl, lockstep, so that
// they hold on a loaded machine).
//
// Seed 004's path-loss run: the ground station is 875 m behind the vehicle's start and the link
// reaches 891 m; the reference (flight-ground, a sinusoid moving away at 1.5 m/s) breaks off about
// 16 m out. With setpoint_loss: hold_last flightd keeps flying the last reference with its
// velocity and the vehicle flies away; with hover it stops where the link broke and lands.
//
// Mocap lost mid-hover (an outage on the camera link): the estimate runs on the IMU alone,
// flightd holds position for mocap_hold_s, then lands and disarms, staying close to where it was.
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

struct Flight {
  int code;
  nlohmann::json summary;
  std::string flightd_log;
};

Flight fly(const std::string& tag, std::vector<std::string> extra) {
  const fs::path dir = fs::temp_directory_path() / ("flight-failsafe-" + std::to_string(getpid()) + "-" + tag);
  fs::create_directories(dir);
  std::vector<std::string> argv = {FLIGHT_BINARY_DIR "/bin/flight-sitl", "--lockstep", "--quiet", "--seed", "3",
                                   "--run-dir", dir.string(), "--json", (dir / "summary.json").string(), "--timeout", "300"};
  for (auto& a : extra)
    if (a == "@DIR") a = dir.string();
  argv.insert(argv.end(), extra.begin(), extra.end());
  const auto r = flight::test::run(argv, (dir / "out.txt").string());
  Flight f{r.code, {}, flight::test::slurp((dir / "flightd.log").string())};
  std::ifstream j(dir / "summary.json");
  if (j) f.summary = nlohmann::json::parse(j, nullptr, false);
  fs::remove_all(dir);
  return f;
}

Flight fly_path_loss(const std::string& policy, double duration_s) {
  return fly("path-" + policy, {"--mission", FLIGHT_SOURCE_DIR "/deploy/missions/follow_start.yaml", "--follow", "--ground-link",
                                FLIGHT_SOURCE_DIR "/deploy/links/path_loss.yaml", "--ground-pattern", "sine", "--ground-speed",
                                "1.5", "--setpoint-loss", policy, "--duration", std::to_string(duration_s)});
}

bool has_event(const nlohmann::json& s, const std::string& part) {
  for (const auto& e : s["events"])
    if (e["text"].get<std::string>().find(part) != std::string::npos) return true;
  return false;
}

}  // namespace

// hold_last flies seed 004's fly-away: the last reference extrapolated forever, away from the
// station. Nothing in the setpoint link brings it back; flightd's geofence (30 m around the origin
// in the shipped config) does: the fallback takes over at the fence, holds inside and lands, and
// the flight fails for it.
TEST(PathLoss, HoldLastFliesAwayUntilTheGeofenceStopsIt) {
  const Flight f = fly_path_loss("hold_last", 32);
  ASSERT_TRUE(f.summary.is_object()) << f.flightd_log;
  EXPECT_EQ(f.code, 1) << f.flightd_log;
  EXPECT_FALSE(f.summary["crashed"].get<bool>());
  const auto& g = f.summary["ground"];
  const double at_loss = g["distance_at_setpoint_loss_m"].get<double>();
  const double max_d = g["max_distance_m"].get<double>();
  std::printf("hold_last: distance at loss %.2f m, final %.2f m, max %.2f m\n", at_loss, g["final_distance_m"].get<double>(), max_d);
  EXPECT_NEAR(at_loss, 891.0, 1.5);
  EXPECT_TRUE(has_event(f.summary, "extrapolating the last reference")) << f.flightd_log;
  EXPECT_GT(max_d, at_loss + 5.0) << "it did fly away first";
  EXPECT_TRUE(has_event(f.summary, "fallback: geofence breached")) << f.flightd_log;
  EXPECT_TRUE(has_event(f.summary, "disarmed: landed after fallback")) << f.flightd_log;
  EXPECT_NE(f.summary["failure"].get<std::string>().find("fallback controller took over"), std::string::npos);
}

TEST(PathLoss, HoverStopsWhereTheLinkBrokeAndLands) {
  const Flight f = fly_path_loss("hover", 40);
  ASSERT_TRUE(f.summary.is_object()) << f.flightd_log;
  EXPECT_EQ(f.code, 0) << f.flightd_log;
  EXPECT_TRUE(f.summary["ok"].get<bool>());
  EXPECT_FALSE(f.summary["crashed"].get<bool>());
  const auto& g = f.summary["ground"];
  const double at_loss = g["distance_at_setpoint_loss_m"].get<double>();
  const double max_d = g["max_distance_m"].get<double>(), final_d = g["final_distance_m"].get<double>();
  std::printf("hover: distance at loss %.2f m, final %.2f m, max %.2f m\n", at_loss, final_d, max_d);
  EXPECT_NEAR(at_loss, 891.0, 1.5);
  EXPECT_LT(max_d, at_loss + 1.0);
  EXPECT_NEAR(final_d, at_loss, 1.0);
  EXPECT_TRUE(has_event(f.summary, "setpoint link lost (")) << f.flightd_log;
  EXPECT_TRUE(has_event(f.summary, "setpoint link lost for")) << f.flightd_log;
  EXPECT_TRUE(has_event(f.summary, "disarmed: landed after failsafe")) << f.flightd_log;
  EXPECT_FALSE(g["duration_reached"].get<bool>()) << "landed and disarmed before --duration";
  EXPECT_LT(f.summary["final_position_m"][2].get<double>(), 0.1);
}

TEST(MocapLost, MidHoverHoldsOnTheImuThenLandsAndDisarms) {
  const fs::path dir = fs::temp_directory_path() / ("flight-mocap-lost-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "mission.yaml") << "name: hover_long_enough\nitems:\n"
                                         "  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 4}\n"
                                         "  - {type: hover, name: hover, duration_s: 12}\n"
                                         "  - {type: land, name: land, descent_mps: 0.4, duration_s: 6}\n";
  // The camera link goes dead 7 s in, mid-hover, and stays dead.
  std::ofstream(dir / "link.yaml") << "link: {outage: {start_s: 7}}\n";
  const Flight f = fly("mocap", {"--mission", (dir / "mission.yaml").string(), "--mocap-link", (dir / "link.yaml").string(),
                                 "--valid-without-mocap", "10"});
  fs::remove_all(dir);
  ASSERT_TRUE(f.summary.is_object()) << f.flightd_log;
  EXPECT_NE(f.code, 0) << "the mission cannot complete";
  EXPECT_FALSE(f.summary["crashed"].get<bool>());
  EXPECT_TRUE(has_event(f.summary, "mocap lost (")) << f.flightd_log;
  EXPECT_TRUE(has_event(f.summary, "mocap lost for")) << f.flightd_log;
  // On the ground the IMU-only estimate's height runs away (about 0.8 m below the ground after
  // 5 s here), so touch-down is seldom seen in it; the landing's time bound disarms instead.
  EXPECT_TRUE(has_event(f.summary, "disarmed: landed after failsafe") ||
              has_event(f.summary, "disarmed: failsafe landing time elapsed"))
      << f.flightd_log;
  EXPECT_FALSE(has_event(f.summary, "failsafe: estimate")) << "the estimate stayed valid: no blind descent";
  const double drift = f.summary["max_horizontal_from_start_m"].get<double>();
  std::printf("mocap lost: at most %.3f m from the start horizontally\n", drift);
  EXPECT_LT(drift, 0.5);
  EXPECT_LT(f.summary["final_position_m"][2].get<double>(), 0.1);
}

// A one-second outage of the ground link mid-way along a line: hover, then the stream again.
TEST(SetpointLink, OutageHoversThenResumesFollowing) {
  const fs::path dir = fs::temp_directory_path() / ("flight-ground-outage-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "link.yaml") << "link: {latency_s: 0.02, outage: {start_s: 7, end_s: 8}}\n";
  const Flight f = fly("outage", {"--mission", FLIGHT_SOURCE_DIR "/deploy/missions/follow_start.yaml", "--follow",
                                  "--ground-link", (dir / "link.yaml").string(), "--ground-pattern", "line",
                                  "--ground-speed", "0.5", "--duration", "12"});
  fs::remove_all(dir);
  ASSERT_TRUE(f.summary.is_object()) << f.flightd_log;
  EXPECT_EQ(f.code, 0) << f.flightd_log;
  EXPECT_TRUE(has_event(f.summary, "setpoint link lost (")) << f.flightd_log;
  EXPECT_TRUE(has_event(f.summary, "setpoint link back")) << f.flightd_log;
  EXPECT_FALSE(has_event(f.summary, "landing")) << f.flightd_log;
  // Back on the stream, which did not wait: 0.5 m/s for the 8 s since the mission ended.
  const double x = f.summary["final_position_m"][0].get<double>();
  std::printf("outage: final x %.2f m\n", x);
  EXPECT_NEAR(x, 4.0, 0.3);
}
