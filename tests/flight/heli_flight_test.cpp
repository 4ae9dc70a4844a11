// Seed 002's 2-DOF helicopter through the whole stack in lockstep: flight-sitl starts flight-sim
// --plant heli2dof (with the step file's torque pulse), flight-mocap, flight-estimator and flightd
// with the heli2dof_lpf_pid plugin, and flies deploy/missions/heli2dof_steps.yaml. The figures
// must be close to the in-process closed loop's (tests/unit/heli2dof_closed_loop_test.cpp: pitch
// 0.2 rad 15 % overshoot, 1.95 s settling; yaw 0.5 rad 13 %, 3.7 s), which has no mocap, no
// estimator and no transport: what the stack adds must not change the response much.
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
  fs::path dir;
};

FlightRun fly(const std::string& tag, const std::vector<std::string>& extra) {
  FlightRun r;
  r.dir = fs::temp_directory_path() / ("flight-heli-test-" + std::to_string(getpid()) + "-" + tag);
  fs::create_directories(r.dir);
  std::vector<std::string> argv = {FLIGHT_SITL, "--lockstep", "--quiet", "--seed", "7", "--run-dir", r.dir.string(),
                                   "--json", (r.dir / "summary.json").string(), "--plot", (r.dir / "heli.svg").string(),
                                   "--timeout", "240", "--model", FLIGHT_SOURCE_DIR "/deploy/models/heli2dof.yaml"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const pid_t pid = flight::test::spawn(argv, (r.dir / "out.txt").string());
  if (pid < 0) return r;
  int st = 0;
  waitpid(pid, &st, 0);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.output = flight::test::slurp((r.dir / "out.txt").string());
  std::ifstream j(r.dir / "summary.json");
  if (j) r.summary = nlohmann::json::parse(j, nullptr, false);
  return r;
}

const std::vector<std::string> kStepFlight = {"--mission", FLIGHT_SOURCE_DIR "/deploy/missions/heli2dof_steps.yaml",
                                              "--controller", FLIGHT_PLUGIN_BUILD_DIR "/heli2dof_lpf_pid.so"};

// A start that never gets going (on a heavily loaded host Fast DDS discovery has been seen to
// take longer than flight-sim's 30 s wait) is made again by flight-sitl itself.
FlightRun fly_steps() { return fly("steps", kStepFlight); }

class HeliFlight : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { run_ = new FlightRun(fly_steps()); }
  static void TearDownTestSuite() { delete run_; }
  static FlightRun* run_;
};
FlightRun* HeliFlight::run_ = nullptr;

}  // namespace

// One flight for every figure (each TEST is a process of its own under ctest, so one TEST).
TEST_F(HeliFlight, StepFileThroughEveryProcessCloseToTheInProcessLoop) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const auto& s = run_->summary;
  ASSERT_TRUE(s.is_object()) << run_->output;
  EXPECT_TRUE(s["ok"].get<bool>());
  EXPECT_TRUE(s["mission_complete"].get<bool>());
  EXPECT_EQ(s["vehicle"], "heli2dof");
  EXPECT_GT(s["truth_samples"].get<int>(), 5900);  // 12 s at 500 Hz
  EXPECT_EQ(s["flightd"]["plugin_errors"].get<int>(), 0);
  EXPECT_EQ(s["steps"].size(), 2u);
  EXPECT_TRUE(fs::exists(run_->dir / "heli.svg"));
  EXPECT_GT(fs::file_size(run_->dir / "heli.svg"), 1000u);
  std::printf("%s\n", run_->output.c_str());

  SCOPED_TRACE("pitch step");
  const auto& p = run_->summary["pitch"];
  ASSERT_TRUE(p.is_object()) << run_->output;
  EXPECT_NEAR(p["size_rad"].get<double>(), 0.2, 1e-9);
  EXPECT_NEAR(p["final_rad"].get<double>(), 0.2, 0.004);
  EXPECT_NEAR(p["overshoot_pct"].get<double>(), 15.0, 5.0);
  EXPECT_TRUE(p["settled"].get<bool>());
  EXPECT_NEAR(p["settling_s"].get<double>(), 1.95, 0.5);
  EXPECT_GT(p["rise_s"].get<double>(), 0.05);
  EXPECT_LT(p["rise_s"].get<double>(), 0.6);
  EXPECT_GT(p["iae"].get<double>(), 0.0);
  // The pitch step barely moves yaw (the decoupler of eq. 15-16).
  EXPECT_LT(p["coupling_rad"].get<double>(), 0.02);

  SCOPED_TRACE("yaw step");
  const auto& y = run_->summary["yaw"];
  ASSERT_TRUE(y.is_object()) << run_->output;
  EXPECT_NEAR(y["size_rad"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(y["final_rad"].get<double>(), 0.5, 0.01);
  EXPECT_NEAR(y["overshoot_pct"].get<double>(), 13.0, 5.0);
  EXPECT_TRUE(y["settled"].get<bool>());
  EXPECT_NEAR(y["settling_s"].get<double>(), 3.7, 0.8);
  // The yaw step moves pitch by a few mrad at most (in process: 1.5 mrad).
  EXPECT_LT(y["coupling_rad"].get<double>(), 0.01);
  EXPECT_LT(run_->summary["coupling"]["yaw_step_into_pitch_rad"].get<double>(), 0.01);

  SCOPED_TRACE("torque pulse");
  const auto& pulses = run_->summary["pulses"];
  ASSERT_EQ(pulses.size(), 1u) << run_->output;
  EXPECT_EQ(pulses[0]["axis"], "pitch");
  EXPECT_GT(pulses[0]["peak_rad"].get<double>(), 1e-3);   // it did push (in process: 16 mrad)
  EXPECT_LT(pulses[0]["peak_rad"].get<double>(), 0.05);
  EXPECT_LT(pulses[0]["recovery_s"].get<double>(), 2.0);  // back within 2 % before the yaw step
}

TEST_F(HeliFlight, AStartThatHangsWithoutAWordIsMadeAgainAndFliesTheSame) {
  // As for the multirotor (sitl_flight_test.cpp): flight-sim's first start hangs silently, deaf
  // to SIGTERM; flight-sitl notices that no step was simulated, reports, and starts again.
  const std::string marker = (fs::temp_directory_path() / ("flight-heli-hang-" + std::to_string(getpid()))).string();
  fs::remove(marker);
  setenv("FLIGHT_SIM_HANG_FIRST_START", marker.c_str(), 1);
  const FlightRun r = fly("hang", kStepFlight);
  unsetenv("FLIGHT_SIM_HANG_FIRST_START");
  fs::remove(marker);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("no step simulated 45 s after start 1 of 3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("flight-sim (pid"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("its log is empty"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(r.dir / "flight-sim.log.stalled-1"));
  EXPECT_NE(r.output.find("flight-sitl: start 2 of 3, on DDS domain "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("after start 2 of 3"), std::string::npos) << r.output;
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  for (const char* axis : {"pitch", "yaw"})
    for (const char* figure : {"overshoot_pct", "settling_s", "final_rad", "iae"})
      EXPECT_EQ(r.summary[axis][figure], run_->summary[axis][figure]) << axis << " " << figure;
  EXPECT_EQ(r.summary["truth_samples"], run_->summary["truth_samples"]);
}

TEST(HeliFlightRefusal, QuadrotorPluginOnTheHeliModelFailsWithAClearMessage) {
  const FlightRun r = fly("mismatch", {"--controller", FLIGHT_PLUGIN_BUILD_DIR "/pid_cascade.so"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("flightd exited"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("outputs rotor commands (a multirotor controller), but the vehicle model is a 2-DOF helicopter"),
            std::string::npos) << r.output;
}
