// Seed 004's packet-loss result, asserted on our stack in lockstep (so it holds on a loaded
// machine): with 40 % of the motion-capture samples lost, LQR still hovers within a centimetre
// (the estimator bridges the gaps on the IMU); with 95 % lost, the estimator's freshness limit
// trips flightd's failsafe and the vehicle lands and disarms instead of drifting away.
#include <unistd.h>

#include <filesystem>
#include <fstream>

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

Flight fly_with_loss(double loss) {
  const fs::path dir = fs::temp_directory_path() / ("flight-loss-" + std::to_string(getpid()) + "-" + std::to_string(loss));
  fs::create_directories(dir);
  std::ofstream(dir / "link.yaml") << "link: {loss: " << loss << "}\n";
  const auto r = flight::test::run({FLIGHT_BINARY_DIR "/bin/flight-sitl", "--lockstep", "--quiet", "--controller", "lqr",
                                    "--seed", "3", "--mission", FLIGHT_SOURCE_DIR "/deploy/missions/can_hover.yaml",
                                    "--mocap-link", (dir / "link.yaml").string(), "--run-dir", dir.string(), "--json",
                                    (dir / "summary.json").string(), "--timeout", "300"},
                                   (dir / "out.txt").string());
  Flight f{r.code, {}, flight::test::slurp((dir / "flightd.log").string())};
  std::ifstream j(dir / "summary.json");
  if (j) f.summary = nlohmann::json::parse(j, nullptr, false);
  fs::remove_all(dir);
  return f;
}
}  // namespace

TEST(MocapLoss, FortyPercentLostStillHovers) {
  const Flight f = fly_with_loss(0.4);
  ASSERT_EQ(f.code, 0) << f.flightd_log;
  EXPECT_TRUE(f.summary["ok"].get<bool>());
  EXPECT_LT(f.summary["hover"]["rms_m"].get<double>(), 0.01);
  EXPECT_EQ(f.flightd_log.find("failsafe"), std::string::npos) << f.flightd_log;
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
