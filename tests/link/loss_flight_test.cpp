// Seed 004's packet-loss result, asserted on our stack in lockstep (so it holds on a loaded
// machine): with 40 % of the motion-capture samples lost, LQR still hovers within a centimetre
// (the estimator bridges the gaps on the IMU); with 95 % lost, the estimator's freshness limit
// trips flightd's failsafe and the vehicle lands and disarms instead of drifting away.
#include <unistd.h>

#include <filesystem>
#include <cstdio>
#include <fstream>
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

Flight fly(const std::string& tag, const std::string& link, const std::string& controller,
           std::vector<std::string> extra = {}) {
  const fs::path dir = fs::temp_directory_path() / ("flight-link-" + std::to_string(getpid()) + "-" + tag);
  fs::create_directories(dir);
  std::ofstream(dir / "link.yaml") << "link: " << link << "\n";
  std::vector<std::string> argv = {FLIGHT_BINARY_DIR "/bin/flight-sitl", "--lockstep", "--quiet", "--controller", controller,
                                   "--seed", "3", "--mission", FLIGHT_SOURCE_DIR "/deploy/missions/can_hover.yaml",
                                   "--mocap-link", (dir / "link.yaml").string(), "--run-dir", dir.string(), "--json",
                                   (dir / "summary.json").string(), "--timeout", "300"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const auto r = flight::test::run(argv, (dir / "out.txt").string());
  Flight f{r.code, {}, flight::test::slurp((dir / "flightd.log").string())};
  std::ifstream j(dir / "summary.json");
  if (j) f.summary = nlohmann::json::parse(j, nullptr, false);
  fs::remove_all(dir);
  return f;
}
}  // namespace

Flight fly_with_loss(double loss) { return fly("loss" + std::to_string(loss), "{loss: " + std::to_string(loss) + "}", "lqr"); }

// Mean over the mission's phases of the estimate's error against the truth.
double mean_estimate_error(const nlohmann::json& s) {
  double sum = 0;
  int n = 0;
  for (const char* p : {"takeoff", "hover", "step", "land"}) {
    sum += s[p]["estimate_rms_m"].get<double>();
    ++n;
  }
  return sum / n;
}
TEST(MocapLoss, FortyPercentLostStillHovers) {
  const Flight f = fly_with_loss(0.4);
  ASSERT_EQ(f.code, 0) << f.flightd_log;
  EXPECT_TRUE(f.summary["ok"].get<bool>());
  EXPECT_LT(f.summary["hover"]["rms_m"].get<double>(), 0.01);
  // "failsafe:" and not "failsafe": the log names the plugin's path, which may contain anything.
  EXPECT_EQ(f.flightd_log.find("failsafe:"), std::string::npos) << f.flightd_log;
  EXPECT_EQ(f.flightd_log.find("mocap lost"), std::string::npos) << f.flightd_log;
}

TEST(MocapLoss, NinetyFivePercentLostLandsInsteadOfFlyingAway) {
  const Flight f = fly_with_loss(0.95);
  EXPECT_NE(f.code, 0);
  ASSERT_TRUE(f.summary.is_object());
  EXPECT_FALSE(f.summary["ok"].get<bool>());
  EXPECT_FALSE(f.summary["crashed"].get<bool>());
  EXPECT_NE(f.flightd_log.find("failsafe: estimate stale or invalid"), std::string::npos) << f.flightd_log;
  // Disarmed on the ground: after touching down, or at the end of the blind descent.
  EXPECT_TRUE(f.flightd_log.find("disarmed: landed after failsafe") != std::string::npos ||
              f.flightd_log.find("disarmed: failsafe descent time elapsed") != std::string::npos)
      << f.flightd_log;
}

// Seed 001's network: poses every 35 ms, delayed by an exponential 30 ms on average (and so
// re-ordered at times), the state-feedback + observer controller. Fusing each pose at the time
// it was seen (the estimator's history) keeps the estimate within millimetres; fusing it at
// arrival, as a filter without that history would, makes it several times worse.
TEST(SeedOneNetwork, DelayCompensationKeepsTheEstimateClose) {
  const std::string link = "{latency_exp_mean_s: 0.030, fifo: false}";
  const Flight with = fly("s001", link, "state_feedback_observer", {"--mocap-rate", "28.571"});
  const Flight without = fly("s001-nc", link, "state_feedback_observer", {"--mocap-rate", "28.571", "--no-delay-compensation"});
  ASSERT_EQ(with.code, 0) << with.flightd_log;
  ASSERT_EQ(without.code, 0) << without.flightd_log;
  const double e_with = mean_estimate_error(with.summary), e_without = mean_estimate_error(without.summary);
  std::printf("estimate error, mean over phases: %.2f mm compensated, %.2f mm at arrival\n", e_with * 1e3, e_without * 1e3);
  EXPECT_LT(e_with, 0.005);
  EXPECT_LT(e_with, 0.6 * e_without);
  EXPECT_LT(with.summary["hover"]["rms_m"].get<double>(), 0.03);
}
