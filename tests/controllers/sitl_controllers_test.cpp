// lqr, state_feedback_observer and lpf_pid fly the default mission (take off, hover 10 s, 1 m step,
// square, return, land) in lockstep through flight-sitl: every process, over Fast DDS, with 1 mm
// mocap noise, as tests/flight/sitl_flight_test.cpp does for pid_cascade.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "child_process.hpp"

namespace fs = std::filesystem;

namespace {

struct FlightRun {
  int exit_code = -1;
  nlohmann::json summary;
  std::string output;
};

FlightRun fly(const std::string& tag, std::vector<std::string> extra,
              const std::string& mission = FLIGHT_SOURCE_DIR "/deploy/missions/default.yaml") {
  const fs::path dir = fs::temp_directory_path() / ("flight-ctl-test-" + std::to_string(getpid()) + "-" + tag);
  fs::create_directories(dir);
  std::vector<std::string> argv = {FLIGHT_SITL, "--lockstep", "--quiet", "--seed", "7", "--run-dir", dir.string(),
                                   "--json", (dir / "summary.json").string(), "--timeout", "300",
                                   // From the source tree, so that a build directory outside it works too.
                                   "--mission", mission,
                                   "--model", FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml",
                                   "--config", FLIGHT_SOURCE_DIR "/deploy/config/flightd.yaml",
                                   "--plugin-dir", FLIGHT_PLUGIN_BUILD_DIR};
  argv.insert(argv.end(), extra.begin(), extra.end());
  FlightRun r;
  const pid_t pid = flight::test::spawn(argv, (dir / "out.txt").string());
  if (pid < 0) return r;
  int st = 0;
  waitpid(pid, &st, 0);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.output = flight::test::slurp((dir / "out.txt").string());
  std::ifstream j(dir / "summary.json");
  if (j) r.summary = nlohmann::json::parse(j, nullptr, false);
  return r;
}

void expect_mission_flown(const FlightRun& r) {
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_TRUE(r.summary["ok"].get<bool>()) << r.output;
  EXPECT_TRUE(r.summary["mission_complete"].get<bool>()) << r.output;
  EXPECT_FALSE(r.summary["crashed"].get<bool>()) << r.output;
  EXPECT_NEAR(r.summary["step"]["step_size_m"].get<double>(), 1.0, 0.02) << r.output;
}

}  // namespace

TEST(ControllerFlight, LqrMeetsTheTargets) {
  const FlightRun r = fly("lqr", {"--controller", "lqr"});
  ASSERT_NO_FATAL_FAILURE(expect_mission_flown(r));
  const auto& s = r.summary;
  EXPECT_LT(s["hover"]["rms_m"].get<double>(), 0.02) << r.output;
  EXPECT_LT(s["step"]["overshoot_pct"].get<double>(), 15.0) << r.output;
  EXPECT_TRUE(s["step"]["settled"].get<bool>()) << r.output;
  EXPECT_LT(s["step"]["settling_s"].get<double>(), 5.0) << r.output;
  EXPECT_LT(s["square"]["max_m"].get<double>(), 1.1) << r.output;
}

TEST(ControllerFlight, StateFeedbackObserverWithThePapersGains) {
  const FlightRun r = fly("sfo", {"--controller", "state_feedback_observer"});
  ASSERT_NO_FATAL_FAILURE(expect_mission_flown(r));
  const auto& s = r.summary;
  EXPECT_LT(s["hover"]["rms_m"].get<double>(), 0.02) << r.output;
  EXPECT_LT(s["step"]["overshoot_pct"].get<double>(), 15.0) << r.output;
  EXPECT_TRUE(s["step"]["settled"].get<bool>()) << r.output;
  // Not under 5 s with the paper's gains: C_xdot = 0.1 gives the velocity loop g * 0.1 = 0.98
  // rad/s and C_x = 0.5 the position loop, so x follows s^2 + 0.98 s + 0.49, poles -0.49 +- 0.49j,
  // whose 5 % settling is about 3 / 0.49 = 6 s. The bandwidth-ratio design below meets 5 s.
  EXPECT_LT(s["step"]["settling_s"].get<double>(), 6.5) << r.output;
}

TEST(ControllerFlight, StateFeedbackObserverDesignedForTheStatedBandwidthRatios) {
  // The paper's rule (each outer loop three times slower than the one inside) from the attitude
  // poles at about 6 rad/s: params/bandwidth_ratio_3.yaml.
  const FlightRun r = fly("sfo-bw", {"--controller", "state_feedback_observer", "--params",
                                     FLIGHT_SOURCE_DIR "/plugins/state_feedback_observer/params/bandwidth_ratio_3.yaml"});
  ASSERT_NO_FATAL_FAILURE(expect_mission_flown(r));
  const auto& s = r.summary;
  EXPECT_LT(s["hover"]["rms_m"].get<double>(), 0.02) << r.output;
  EXPECT_LT(s["step"]["overshoot_pct"].get<double>(), 15.0) << r.output;
  EXPECT_TRUE(s["step"]["settled"].get<bool>()) << r.output;
  EXPECT_LT(s["step"]["settling_s"].get<double>(), 5.0) << r.output;
}

TEST(ControllerFlight, StateFeedbackObserverAtThePapers35msPeriod) {
  // Seed 001 flies at 35 ms (28.57 Hz, inside flightd's 10..2000 Hz): every dynamic part is
  // re-discretised by Tustin at that period in create().
  const FlightRun r = fly("sfo-35ms", {"--controller", "state_feedback_observer", "--rate", "28.57", "--params",
                                       FLIGHT_SOURCE_DIR "/plugins/state_feedback_observer/params/seed001_35ms.yaml"});
  ASSERT_NO_FATAL_FAILURE(expect_mission_flown(r));
  const auto& s = r.summary;
  EXPECT_LT(s["hover"]["rms_m"].get<double>(), 0.02) << r.output;
  EXPECT_LT(s["step"]["overshoot_pct"].get<double>(), 15.0) << r.output;
  EXPECT_TRUE(s["step"]["settled"].get<bool>()) << r.output;
  EXPECT_LT(s["step"]["settling_s"].get<double>(), 6.5) << r.output;  // the paper's gains: see above
}

TEST(ControllerFlight, LqrAt35ms) {
  const FlightRun r = fly("lqr-35ms", {"--controller", "lqr", "--rate", "28.57"});
  ASSERT_NO_FATAL_FAILURE(expect_mission_flown(r));
  const auto& s = r.summary;
  EXPECT_LT(s["hover"]["rms_m"].get<double>(), 0.02) << r.output;
  EXPECT_LT(s["step"]["overshoot_pct"].get<double>(), 15.0) << r.output;
  EXPECT_LT(s["step"]["settling_s"].get<double>(), 5.0) << r.output;
}

TEST(ControllerFlight, LpfPidMeetsTheTargets) {
  // Seed 002's LPF-PID on the attitude axes and altitude, with its default quadrotor gains.
  const FlightRun r = fly("lpf", {"--controller", "lpf_pid"});
  ASSERT_NO_FATAL_FAILURE(expect_mission_flown(r));
  const auto& s = r.summary;
  EXPECT_LT(s["hover"]["rms_m"].get<double>(), 0.02) << r.output;
  EXPECT_LT(s["step"]["overshoot_pct"].get<double>(), 15.0) << r.output;
  EXPECT_TRUE(s["step"]["settled"].get<bool>()) << r.output;
  EXPECT_LT(s["step"]["settling_s"].get<double>(), 5.0) << r.output;
  EXPECT_LT(s["square"]["max_m"].get<double>(), 1.1) << r.output;
  EXPECT_LT(s["takeoff"]["max_m"].get<double>(), 0.2) << r.output;
}

TEST(ControllerFlight, EveryPluginFollowsACircleWithTheReferencesAccelerationFedForward) {
  // deploy/missions/compare.yaml: two laps of a 0.5 m circle at 0.52 m/s. With the flat tilt and
  // tilt rate fed forward (lib/control/flat_feedforward.hpp) every plugin stays within about a
  // centimetre of the reference; pid_cascade without it lags by 7-8 cm, each loop inside adding
  // its share, which is what the feed-forward removes.
  const std::string mission = FLIGHT_SOURCE_DIR "/deploy/missions/compare.yaml";
  for (const char* plugin : {"pid_cascade", "lqr", "state_feedback_observer", "lpf_pid"}) {
    const FlightRun r = fly(std::string("circle-") + plugin, {"--controller", plugin}, mission);
    ASSERT_NO_FATAL_FAILURE(expect_mission_flown(r)) << plugin;
    EXPECT_LT(r.summary["circle"]["rms_m"].get<double>(), 0.01) << plugin << "\n" << r.output;
    EXPECT_LT(r.summary["circle"]["max_m"].get<double>(), 0.02) << plugin << "\n" << r.output;
    EXPECT_GT(r.summary["circle"]["effort_rms_radps"].get<double>(), 0.0) << plugin;
  }
  const fs::path params = fs::temp_directory_path() / ("flight-ctl-test-noff-" + std::to_string(getpid()) + ".yaml");
  std::ofstream(params) << "acceleration_feedforward: false\n";
  const FlightRun r = fly("circle-noff", {"--controller", "pid_cascade", "--params", params.string()}, mission);
  fs::remove(params);
  ASSERT_NO_FATAL_FAILURE(expect_mission_flown(r));
  EXPECT_GT(r.summary["circle"]["rms_m"].get<double>(), 0.04) << r.output;
}
