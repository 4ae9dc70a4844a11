// `trigger: estimate` flying the whole stack in real time (flight-sitl without --lockstep): the
// default mission (take off, hover 10 s, 1 m step, square, return, land) with 1 mm mocap noise,
// held to the same figures as the timer-driven flight (sitl_flight_test.cpp), and the loop rate
// the controllers were designed for kept although estimates come faster than it.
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

// One real-time flight through flight-sitl with `--trigger estimate --sensor-priority 60` and the
// given mission arguments, in a run directory of its own: how it ended, what it printed, its summary.
struct Flight {
  fs::path dir;
  pid_t pid = -1;
  bool exited_ok = false;
  std::string out;
  nlohmann::json summary;
};

Flight fly_estimate_triggered(const std::string& tag, const std::vector<std::string>& args) {
  Flight f;
  f.dir = fs::temp_directory_path() / ("flight-trigger-" + tag + "-test-" + std::to_string(getpid()));
  fs::create_directories(f.dir);
  std::vector<std::string> argv = {FLIGHT_SITL, "--trigger", "estimate", "--sensor-priority", "60", "--quiet", "--seed", "7",
                                   "--run-dir", f.dir.string(), "--json", (f.dir / "summary.json").string(), "--timeout", "240"};
  argv.insert(argv.end(), args.begin(), args.end());
  f.pid = flight::test::spawn(argv, (f.dir / "out.txt").string());
  if (f.pid <= 0) return f;
  int st = 0;
  waitpid(f.pid, &st, 0);
  f.exited_ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
  f.out = flight::test::slurp((f.dir / "out.txt").string());
  std::ifstream j(f.dir / "summary.json");
  f.summary = nlohmann::json::parse(j, nullptr, false);
  return f;
}

}  // namespace

TEST(EstimateTriggeredFlight, DefaultMissionInRealTimeMeetsTheFoundationTargets) {
  // The domain: flight-sitl leases a free one (10..39), as for the neighbouring flight tests.
  // (233..240 cannot be used: Fast DDS's port mapping stops at domain 232.)
  const Flight f = fly_estimate_triggered(
      "quad", {"--mission", FLIGHT_SOURCE_DIR "/deploy/missions/default.yaml", "--model", FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml",
               "--config", FLIGHT_SOURCE_DIR "/deploy/config/flightd.yaml", "--plugin-dir", FLIGHT_PLUGIN_BUILD_DIR});
  ASSERT_GT(f.pid, 0);
  const std::string& out = f.out;
  const fs::path& dir = f.dir;
  ASSERT_TRUE(f.exited_ok) << out;
  const auto& s = f.summary;
  ASSERT_TRUE(s.is_object()) << out;
  EXPECT_TRUE(s["ok"].get<bool>()) << out;
  EXPECT_TRUE(s["mission_complete"].get<bool>()) << out;
  EXPECT_FALSE(s["crashed"].get<bool>()) << out;
  EXPECT_NE(flight::test::slurp((dir / "flightd.log").string()).find("estimate-triggered"), std::string::npos)
      << "flightd did not run with trigger: estimate";
  // The sensor path ran real-time where the machine allows it (root here; an unprivileged run is
  // told it was refused), and each of its processes said how old the samples were on arrival.
  const std::string sim_log = flight::test::slurp((dir / "flight-sim.log").string());
  const std::string mocap_log = flight::test::slurp((dir / "flight-mocap.log").string());
  const std::string est_log = flight::test::slurp((dir / "flight-estimator.log").string());
  const std::string granted = geteuid() == 0 ? "SCHED_FIFO priority 60" : "SCHED_FIFO priority 60 refused";
  EXPECT_NE(sim_log.find("step loop: " + granted), std::string::npos) << sim_log;
  for (const auto* log : {&sim_log, &mocap_log, &est_log})
    EXPECT_NE(log->find("DDS delivery thread"), std::string::npos) << *log;
  EXPECT_NE(mocap_log.find(granted), std::string::npos) << mocap_log;
  EXPECT_NE(est_log.find(granted), std::string::npos) << est_log;
  EXPECT_NE(sim_log.find("sensor path: a step's messages were written p50 "), std::string::npos) << sim_log;
  EXPECT_NE(mocap_log.find("sensor path: truth reached flight-mocap p50 "), std::string::npos) << mocap_log;
  EXPECT_NE(est_log.find("sensor path: mocap samples reached flight-estimator p50 "), std::string::npos) << est_log;
  // The same bounds as the timer-driven flight.
  EXPECT_LT(s["hover"]["rms_m"].get<double>(), 0.02) << out;
  EXPECT_GT(s["hover"]["samples"].get<int>(), 4000) << out;
  EXPECT_LT(s["step"]["overshoot_pct"].get<double>(), 15.0) << out;
  EXPECT_TRUE(s["step"]["settled"].get<bool>()) << out;
  EXPECT_LT(s["step"]["settling_s"].get<double>(), 5.0) << out;
  EXPECT_LT(s["square"]["max_m"].get<double>(), 1.1) << out;
  // 600 estimates a second (IMU and mocap) and still about 500 cycles a second; a busy machine
  // loses some (timeouts run them late), never adds any.
  const auto& loop = s["flightd"];
  ASSERT_TRUE(loop.contains("cycles")) << out;
  // flightd runs a little longer than the flight it reports (its status is read at the end): up
  // to a few seconds more at 500 Hz stays below 550 per simulated second, a cycle per estimate
  // (600 a second) does not.
  const double cycles = loop["cycles"].get<double>(), sim_s = s["sim_s"].get<double>();
  EXPECT_GT(cycles, 400.0 * sim_s) << out;
  EXPECT_LT(cycles, 550.0 * sim_s) << out;
  // Timeouts are estimates that came late: 0.5-5 % of cycles on a busy shared machine; a rule that
  // waited past its estimates would time out on most.
  EXPECT_LT(loop["trigger_timeouts"].get<double>(), 0.2 * cycles) << out;
}

// The same trigger on seed 002's 2-DOF helicopter, flown in real time. The rule does not depend on
// the vehicle, so the helicopter's step file must fly with it as the quadrotor's mission does, at
// the loop rate its lpf_pid was designed for. The bounds are those of the real-time
// timer-driven flight (pitch settling in 2.0-3.0 s with 16-20 % overshoot, yaw in 3.65 s with
// 13.5 %, where lockstep gives 1.95 s and 3.7 s), with room for a shared machine.
TEST(EstimateTriggeredFlight, HelicopterStepFileInRealTime) {
  const Flight f = fly_estimate_triggered(
      "heli", {"--model", FLIGHT_SOURCE_DIR "/deploy/models/heli2dof.yaml", "--mission", FLIGHT_SOURCE_DIR "/deploy/missions/heli2dof_steps.yaml",
               "--controller", FLIGHT_PLUGIN_BUILD_DIR "/heli2dof_lpf_pid.so"});
  ASSERT_GT(f.pid, 0);
  const std::string& out = f.out;
  const fs::path& dir = f.dir;
  ASSERT_TRUE(f.exited_ok) << out;
  const auto& s = f.summary;
  ASSERT_TRUE(s.is_object()) << out;
  EXPECT_TRUE(s["ok"].get<bool>()) << out;
  EXPECT_TRUE(s["mission_complete"].get<bool>()) << out;
  EXPECT_EQ(s["vehicle"], "heli2dof");
  // flight-sitl passed the trigger and the sensor path's priority on (it once dropped both for
  // the helicopter without a word).
  EXPECT_NE(flight::test::slurp((dir / "flightd.log").string()).find("estimate-triggered"), std::string::npos)
      << "flightd did not run with trigger: estimate";
  EXPECT_NE(flight::test::slurp((dir / "flight-estimator.log").string()).find("DDS delivery thread"), std::string::npos);
  const auto& loop = s["flightd"];
  ASSERT_TRUE(loop.contains("trigger_timeouts")) << out;
  const double cycles = loop["cycles"].get<double>(), sim_s = s["sim_s"].get<double>();
  EXPECT_GT(cycles, 400.0 * sim_s) << out;
  EXPECT_LT(cycles, 550.0 * sim_s) << out;
  EXPECT_LT(loop["trigger_timeouts"].get<double>(), 0.2 * cycles) << out;
  EXPECT_EQ(loop["plugin_errors"].get<int>(), 0) << out;

  const auto& p = s["pitch"];
  ASSERT_TRUE(p.is_object()) << out;
  EXPECT_TRUE(p["settled"].get<bool>()) << out;
  // Either about 2.0 or about 2.95 s: a late, small swing either stays inside the 2 % band or
  // just leaves it (five flights in a row here: 2.96, 2.97, 2.97, 2.06, 2.97 s).
  EXPECT_LT(p["settling_s"].get<double>(), 3.6) << out;
  EXPECT_LT(p["overshoot_pct"].get<double>(), 45.0) << out;
  EXPECT_NEAR(p["final_rad"].get<double>(), 0.2, 0.03) << out;
  const auto& y = s["yaw"];
  ASSERT_TRUE(y.is_object()) << out;
  EXPECT_TRUE(y["settled"].get<bool>()) << out;
  EXPECT_NEAR(y["settling_s"].get<double>(), 3.65, 0.8) << out;
  EXPECT_NEAR(y["overshoot_pct"].get<double>(), 13.5, 5.0) << out;
  EXPECT_NEAR(y["final_rad"].get<double>(), 0.5, 0.01) << out;
  ASSERT_EQ(s["pulses"].size(), 1u) << out;
  EXPECT_LT(s["pulses"][0]["recovery_s"].get<double>(), 2.0) << out;
}
