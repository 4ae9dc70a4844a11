// Hot-swap in flight, through every process in lockstep: deploy/missions/swap_tour.yaml swaps
// through all twelve ordered pairs of pid_cascade, lqr, state_feedback_observer and lpf_pid while
// hovering at 1 m, then again while flying circles. flight-sitl's summary lists each swap with what flightd
// measured and what the true position says.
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

TEST(SwapFlight, EveryOrderedPairHoveringAndOnACircle) {
  const fs::path dir = fs::temp_directory_path() / ("flight-swap-test-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::vector<std::string> argv = {FLIGHT_SITL, "--lockstep", "--quiet", "--seed", "7", "--run-dir", dir.string(),
                                         "--json", (dir / "summary.json").string(), "--timeout", "600",
                                         "--mission", FLIGHT_SOURCE_DIR "/deploy/missions/swap_tour.yaml",
                                         "--model", FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml",
                                         "--config", FLIGHT_SOURCE_DIR "/deploy/config/flightd.yaml",
                                         "--plugin-dir", FLIGHT_PLUGIN_BUILD_DIR};
  const pid_t pid = flight::test::spawn(argv, (dir / "out.txt").string());
  ASSERT_GT(pid, 0);
  int st = 0;
  waitpid(pid, &st, 0);
  const std::string out = flight::test::slurp((dir / "out.txt").string());
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << out;
  std::ifstream f(dir / "summary.json");
  const auto s = nlohmann::json::parse(f, nullptr, false);
  ASSERT_TRUE(s.is_object()) << out;
  EXPECT_TRUE(s["mission_complete"].get<bool>()) << out;
  EXPECT_FALSE(s["crashed"].get<bool>()) << out;
  const auto& swaps = s["swaps"];
  ASSERT_EQ(swaps.size(), 24u) << out;
  const std::vector<std::pair<std::string, std::string>> order = {
      {"pid_cascade", "lqr"}, {"lqr", "state_feedback_observer"}, {"state_feedback_observer", "pid_cascade"},
      {"pid_cascade", "state_feedback_observer"}, {"state_feedback_observer", "lqr"}, {"lqr", "pid_cascade"},
      {"pid_cascade", "lpf_pid"}, {"lpf_pid", "lqr"}, {"lqr", "lpf_pid"},
      {"lpf_pid", "state_feedback_observer"}, {"state_feedback_observer", "lpf_pid"}, {"lpf_pid", "pid_cascade"}};
  const size_t pairs = order.size();
  for (size_t i = 0; i < swaps.size(); ++i) {
    const auto& w = swaps[i];
    const bool hovering = i < pairs;
    SCOPED_TRACE("swap " + std::to_string(i + 1) + (hovering ? " hovering: " : " on the circle: ") + w.dump());
    EXPECT_EQ(w["from"].get<std::string>(), order[i % pairs].first);
    EXPECT_EQ(w["to"].get<std::string>(), order[i % pairs].second);
    EXPECT_EQ(w["result"].get<std::string>(), "switched");
    EXPECT_LT(w["output_step"].get<double>(), 0.01);
    EXPECT_EQ(w["missed_cycles"].get<uint64_t>(), 0u);
    // Hovering and on the circle alike: with the reference's acceleration fed forward every
    // controller tracks the circle within about a centimetre, so what is left is the swap's own.
    (void)hovering;
    EXPECT_LT(w["true_deviation_m"].get<double>(), 0.02);
    EXPECT_LT(w["altitude_loss_m"].get<double>(), 0.02);
  }
}
