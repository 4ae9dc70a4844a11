// The whole loop in lockstep, as separate processes over Fast DDS (flight-sitl starts flight-sim,
// flight-mocap, flight-estimator and flightd): take off to 1 m, hover 10 s, a 1 m step, a square
// of waypoints, land, with 1 mm mocap noise. Checks the foundation's figures, that the result is
// the same on a loaded machine as on an idle one, that a start where a process hangs without a
// word is made again, and that a process that dies fails the flight.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "test_domain.hpp"

namespace fs = std::filesystem;

namespace {

struct FlightRun {
  int exit_code = -1;
  nlohmann::json summary;
  std::string output;
};

using flight::test::spawn;
using flight::test::slurp;


FlightRun fly(const std::string& tag, std::vector<std::string> extra) {
  const fs::path dir = fs::temp_directory_path() / ("flight-sitl-test-" + std::to_string(getpid()) + "-" + tag);
  fs::create_directories(dir);
  std::vector<std::string> argv = {FLIGHT_SITL, "--lockstep", "--quiet", "--seed", "7", "--run-dir", dir.string(),
                                   "--json", (dir / "summary.json").string(), "--timeout", "300"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  FlightRun r;
  const pid_t pid = spawn(argv, (dir / "out.txt").string());
  if (pid < 0) return r;
  int st = 0;
  waitpid(pid, &st, 0);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.output = slurp((dir / "out.txt").string());
  std::ifstream j(dir / "summary.json");
  if (j) r.summary = nlohmann::json::parse(j, nullptr, false);
  return r;
}

class LockstepFlight : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { idle_ = new FlightRun(fly("idle", {})); }
  static void TearDownTestSuite() { delete idle_; }
  static FlightRun* idle_;
};
FlightRun* LockstepFlight::idle_ = nullptr;

}  // namespace

TEST_F(LockstepFlight, DefaultMissionMeetsTheFoundationTargets) {
  ASSERT_EQ(idle_->exit_code, 0) << idle_->output;
  const auto& s = idle_->summary;
  ASSERT_TRUE(s.is_object()) << idle_->output;
  EXPECT_TRUE(s["ok"].get<bool>());
  EXPECT_TRUE(s["mission_complete"].get<bool>());
  EXPECT_FALSE(s["crashed"].get<bool>());
  // Foundation issue: hover RMS below 2 cm, step overshoot below 15 % (seed 000's worst case),
  // 5 % settling below 5 s.
  EXPECT_LT(s["hover"]["rms_m"].get<double>(), 0.02);
  EXPECT_GT(s["hover"]["samples"].get<int>(), 4000);  // 10 s at 500 Hz: the phase really was flown
  EXPECT_LT(s["step"]["overshoot_pct"].get<double>(), 15.0);
  EXPECT_TRUE(s["step"]["settled"].get<bool>());
  EXPECT_LT(s["step"]["settling_s"].get<double>(), 5.0);
  EXPECT_NEAR(s["step"]["step_size_m"].get<double>(), 1.0, 0.01);  // from where the hover held
  // The square is flown: every corner reached within 10 cm at the end of its segment shows as a
  // max error bounded by the 1 m jump plus a little.
  EXPECT_LT(s["square"]["max_m"].get<double>(), 1.1);
  EXPECT_GT(s["realtime_factor"].get<double>(), 1.0) << "lockstep should run faster than real time";
}

TEST_F(LockstepFlight, SameResultOnALoadedMachine) {
  ASSERT_EQ(idle_->exit_code, 0) << idle_->output;
  // Two CPU hogs on a two-core machine: every process of the flight competes for the CPU.
  const fs::path log = fs::temp_directory_path() / ("stress-" + std::to_string(getpid()) + ".txt");
  const pid_t stress = spawn({"stress-ng", "--cpu", "2", "--timeout", "240s", "--quiet"}, log.string());
  ASSERT_GT(stress, 0) << "stress-ng is needed for this test (deploy/install-deps.sh installs it)";
  usleep(300 * 1000);
  int st = 0;
  ASSERT_EQ(waitpid(stress, &st, WNOHANG), 0) << "stress-ng did not start: " << slurp(log.string());
  const FlightRun loaded = fly("loaded", {});
  kill(stress, SIGTERM);
  waitpid(stress, &st, 0);
  ASSERT_EQ(loaded.exit_code, 0) << loaded.output;
  // Lockstep: simulated time, seeded noise, one cycle per step. The figures must be identical,
  // not just close.
  for (const char* phase : {"takeoff", "hover", "step", "square", "return", "land"}) {
    EXPECT_EQ(loaded.summary[phase]["rms_m"], idle_->summary[phase]["rms_m"]) << phase;
    EXPECT_EQ(loaded.summary[phase]["max_m"], idle_->summary[phase]["max_m"]) << phase;
    EXPECT_EQ(loaded.summary[phase]["samples"], idle_->summary[phase]["samples"]) << phase;
  }
  EXPECT_EQ(loaded.summary["step"]["overshoot_pct"], idle_->summary["step"]["overshoot_pct"]);
}

TEST_F(LockstepFlight, AStartThatHangsWithoutAWordIsMadeAgainAndFliesTheSame) {
  // flight-sim's first start hangs where its participant would be made, says nothing and does
  // not heed SIGTERM, as a process stuck inside Fast DDS's creation does. No process reports a
  // stall, so flight-sitl must notice on its own that no step was simulated, say what each
  // process was doing, and start them all again; the flight is then the one an undisturbed
  // start flies.
  const std::string marker = (fs::temp_directory_path() / ("flight-sitl-hang-" + std::to_string(getpid()))).string();
  fs::remove(marker);
  setenv("FLIGHT_SIM_HANG_FIRST_START", marker.c_str(), 1);
  const FlightRun r = fly("hang", {});
  unsetenv("FLIGHT_SIM_HANG_FIRST_START");
  fs::remove(marker);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("no step simulated 45 s after start 1 of 3"), std::string::npos) << r.output;
  // The report of the hung start: flight-sim asleep with an empty log, the others waiting.
  EXPECT_NE(r.output.find("flight-sim (pid"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is still running: state S"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("its log is empty"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("flightd (pid"), std::string::npos) << r.output;
  // Once: the new start, on a domain of its own, got going.
  EXPECT_NE(r.output.find("flight-sitl: start 2 of 3, on DDS domain "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("after start 2 of 3"), std::string::npos) << r.output;
  ASSERT_TRUE(r.summary.is_object());
  ASSERT_TRUE(idle_->summary.is_object());
  EXPECT_TRUE(r.summary["ok"].get<bool>());
  for (const char* phase : {"takeoff", "hover", "step", "square", "return", "land"}) {
    EXPECT_EQ(r.summary[phase]["rms_m"], idle_->summary[phase]["rms_m"]) << phase;
    EXPECT_EQ(r.summary[phase]["max_m"], idle_->summary[phase]["max_m"]) << phase;
    EXPECT_EQ(r.summary[phase]["samples"], idle_->summary[phase]["samples"]) << phase;
  }
}

using flight::test::children_of;

// Running, not a zombie or gone.
bool running(pid_t pid) {
  const char state = flight::test::process_state(pid);
  return state != 0 && state != 'Z' && state != 'X';
}

TEST(LockstepFlightFaults, ALauncherKilledMidFlightLeavesNothingRunning) {
  // SIGKILL gives flight-sitl no chance to stop what it started (a test's timeout does this).
  // Its processes must end anyway: each gets SIGTERM when its parent dies.
  const fs::path dir = fs::temp_directory_path() / ("flight-sitl-test-" + std::to_string(getpid()) + "-orphans");
  fs::create_directories(dir);
  const pid_t sitl = spawn({FLIGHT_SITL, "--lockstep", "--quiet", "--run-dir", dir.string(), "--timeout", "300"},
                           (dir / "out.txt").string());
  ASSERT_GT(sitl, 0);
  std::vector<pid_t> kids;
  for (int i = 0; i < 200 && kids.size() < 4; ++i) {
    usleep(50 * 1000);
    kids = children_of(sitl);
  }
  ASSERT_EQ(kids.size(), 4u) << "flight-sim, flight-mocap, flight-estimator, flightd";
  // Flying, so that the processes are past their start.
  for (int i = 0; i < 300 && slurp((dir / "flightd.log").string()).find("armed") == std::string::npos; ++i) usleep(100 * 1000);
  kill(sitl, SIGKILL);
  int st = 0;
  waitpid(sitl, &st, 0);
  std::vector<pid_t> left = kids;
  for (int i = 0; i < 100 && !left.empty(); ++i) {
    usleep(100 * 1000);
    std::erase_if(left, [](pid_t p) { return !running(p); });
  }
  for (pid_t p : left) kill(p, SIGKILL);  // not to leave them to the next test
  EXPECT_TRUE(left.empty()) << left.size() << " of flight-sitl's 4 processes still running 10 s after it was killed";
}

TEST(LockstepFlightFaults, AProcessThatDiesFailsTheFlight) {
  // flightd cannot load its controller and exits with code 3: the launcher must notice, stop the
  // others and fail, not wait for a mission that never flies.
  const FlightRun r = fly("dead", {"--controller", "/nonexistent/controller.so"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("flightd exited with code 3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
  ASSERT_TRUE(r.summary.is_object());
  EXPECT_FALSE(r.summary["ok"].get<bool>());
}

// Through every process: a controller that goes wrong in flight (1e12 N from its 401st step) is
// taken over by flightd's fallback, which lands the vehicle; the flight is FAILED and says why.
TEST(LockstepFlightFaults, AControllerThatGoesWrongIsLandedByTheFallbackAndTheFlightFails) {
  const FlightRun r = fly("fallback", {"--plugin-dir", FLIGHT_FAULT_PLUGIN_DIR, "--controller", "huge_later"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_FALSE(r.summary["ok"].get<bool>());
  EXPECT_NE(r.summary["failure"].get<std::string>().find("fallback controller took over"), std::string::npos) << r.output;
  EXPECT_FALSE(r.summary["crashed"].get<bool>());
  EXPECT_LT(r.summary["final_position_m"][2].get<double>(), 0.1) << "landed";
  bool landed = false;
  for (const auto& e : r.summary["events"]) landed = landed || e["text"].get<std::string>() == "disarmed: landed after fallback";
  EXPECT_TRUE(landed) << r.output;
  EXPECT_NE(r.output.find("result: FAILED: flightd's fallback controller took over"), std::string::npos) << r.output;
}

// A controller that never lifts the vehicle "lands" at the end of the mission all the same.
TEST(LockstepFlightFaults, AVehicleThatNeverLeftTheGroundFailsTheFlight) {
  const FlightRun r = fly("grounded", {"--plugin-dir", FLIGHT_FAULT_PLUGIN_DIR, "--controller", "grounded"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_FALSE(r.summary["ok"].get<bool>());
  EXPECT_NE(r.summary["failure"].get<std::string>().find("never left the ground"), std::string::npos) << r.output;
}

// A controller that crashes (SIGSEGV) or calls exit(0) in flight, through every process: flightd
// lands the vehicle on its fallback, then exits with 71 so that a service manager restarts it.
TEST(LockstepFlightFaults, AControllerThatCrashesOrExitsInFlightDoesNotLoseTheVehicle) {
  for (const char* name : {"segv_step", "exit_step"}) {
    SCOPED_TRACE(name);
    const FlightRun r = fly(name, {"--plugin-dir", FLIGHT_FAULT_PLUGIN_DIR, "--controller", name});
    EXPECT_EQ(r.exit_code, 1) << r.output;
    ASSERT_TRUE(r.summary.is_object()) << r.output;
    EXPECT_FALSE(r.summary["ok"].get<bool>());
    EXPECT_FALSE(r.summary["crashed"].get<bool>()) << r.output;
    EXPECT_LT(r.summary["final_position_m"][2].get<double>(), 0.1) << "landed";
    bool landed = false, crashed_event = false;
    for (const auto& e : r.summary["events"]) {
      const auto text = e["text"].get<std::string>();
      landed = landed || text == "disarmed: landed after fallback";
      crashed_event = crashed_event || text.find("controller crashed in step()") != std::string::npos;
    }
    EXPECT_TRUE(landed) << r.output;
    EXPECT_TRUE(crashed_event) << r.output;
    EXPECT_NE(r.summary["failure"].get<std::string>().find("fallback controller took over"), std::string::npos) << r.output;
  }
}

// A plugin that ends flightd itself in the hover (_exit(0): no handler of flightd's runs, and the
// status is 0). flight-sitl starts flightd again as its unit would; the new flightd finds the
// resume file the old one kept, takes the vehicle in the air on its fallback and lands it. In
// lockstep the simulated time stands still while no command comes, so the restart costs no
// height; real time is measured in docs/safety.md.
TEST(LockstepFlightFaults, AFlightdThatEndsInFlightIsRestartedAndTheNewOneLandsTheVehicle) {
  const FlightRun r = fly("restart", {"--plugin-dir", FLIGHT_FAULT_PLUGIN_DIR, "--controller", "exit_hover", "--restart-flightd"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_FALSE(r.summary["ok"].get<bool>());
  EXPECT_FALSE(r.summary["crashed"].get<bool>()) << r.output;
  EXPECT_NE(r.output.find("flightd exited with code 0 at z = "), std::string::npos) << r.output;
  ASSERT_EQ(r.summary["flightd_restarts"].size(), 1u) << r.output;
  const auto& restart = r.summary["flightd_restarts"][0];
  EXPECT_GT(restart["z_m"].get<double>(), 0.9) << "it ended in the hover at 1 m";
  EXPECT_GE(restart["took_over_after_s"].get<double>(), 0.0) << r.output;
  EXPECT_LT(restart["height_lost_m"].get<double>(), 0.03) << r.output;
  bool resumed = false, landed = false;
  for (const auto& e : r.summary["events"]) {
    const auto text = e["text"].get<std::string>();
    resumed = resumed || text.rfind("fallback: resumed after a restart in flight; holding at", 0) == 0;
    landed = landed || text == "disarmed: landed after fallback";
  }
  EXPECT_TRUE(resumed) << r.output;
  EXPECT_TRUE(landed) << r.output;
  EXPECT_LT(r.summary["final_position_m"][2].get<double>(), 0.1) << "landed";
  EXPECT_NE(r.summary["failure"].get<std::string>().find("resumed after a restart in flight"), std::string::npos) << r.output;
  // Ended by the landing, not by the wall clock: flight-sitl may first hear the new flightd once
  // it has landed (seen in a full run, where the flight then ran on for 300 s).
  EXPECT_EQ(r.summary["failure"].get<std::string>().find("wall-clock timeout"), std::string::npos) << r.output;
}

// Two launchers started at the same instant on one domain the caller chose: one flies, the other
// refuses at once with the reason and starts nothing (no process of its own left behind). Each
// used to listen 2 s for the other's writers, hear nothing, and fly: two flights on one domain.
TEST(LockstepFlightFaults, TwoLaunchersOnOneChosenDomainFlyOnce) {
  const int domain = flight::test::leased_domain(110, 129);
  ASSERT_GE(domain, 0);
  pid_t sitl[2];
  fs::path dir[2];
  for (int i = 0; i < 2; ++i) {
    dir[i] = fs::temp_directory_path() / ("flight-sitl-test-" + std::to_string(getpid()) + "-twice-" + std::to_string(i));
    fs::create_directories(dir[i]);
  }
  for (int i = 0; i < 2; ++i)
    sitl[i] = spawn({FLIGHT_SITL, "--lockstep", "--quiet", "--domain", std::to_string(domain), "--mission",
                     std::string(FLIGHT_SOURCE_DIR) + "/tests/recorder/short_mission.yaml", "--run-dir", dir[i].string(),
                     "--timeout", "300"},
                    (dir[i] / "out.txt").string());
  ASSERT_GT(sitl[0], 0);
  ASSERT_GT(sitl[1], 0);
  // The one that refuses does so before it starts anything: it never has a child.
  int code[2] = {-1, -1};
  size_t most_children[2] = {0, 0};
  for (int left = 2; left > 0;) {
    for (int i = 0; i < 2; ++i) {
      if (code[i] != -1) continue;
      most_children[i] = std::max(most_children[i], children_of(sitl[i]).size());
      int st = 0;
      if (waitpid(sitl[i], &st, WNOHANG) == sitl[i]) {
        code[i] = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
        --left;
      }
    }
    usleep(20 * 1000);
  }
  const int flew = code[0] == 0 ? 0 : 1, refused = 1 - flew;
  EXPECT_EQ(code[flew], 0) << slurp((dir[flew] / "out.txt").string());
  EXPECT_EQ(code[refused], 4) << slurp((dir[refused] / "out.txt").string());
  EXPECT_NE(slurp((dir[refused] / "out.txt").string()).find("refusing to fly a second one on it"), std::string::npos)
      << slurp((dir[refused] / "out.txt").string());
  EXPECT_EQ(most_children[refused], 0u);
  EXPECT_EQ(most_children[flew], 4u);
}
