// flight-sitl's failsafe report (services/sitl/follow_report.hpp): events read back from a
// flightd log, distances from the ground station against the truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "follow_report.hpp"

using namespace flight::sitl;

TEST(FollowReport, EventsComeBackOnceEachWithTheirTimes) {
  const auto path = std::filesystem::temp_directory_path() / ("follow_report_" + std::to_string(getpid()) + ".log");
  std::ofstream(path) << "flightd [info] controller 'x' loaded from /a/failsafe/dir\n"
                         "flightd [info] event at 12.500 s: setpoint link lost (newest 0.25 s old): hovering at 1 2 3\n"
                         "flightd [info] event: setpoint link lost (newest 0.25 s old): hovering at 1 2 3\n"
                         "flightd [info] event at 17.500 s: setpoint link lost for 5.0 s: landing\n";
  const auto ev = read_flightd_events(path.string(), 2'500'000'000);
  std::filesystem::remove(path);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_DOUBLE_EQ(ev[0]["t_s"].get<double>(), 10.0);
  EXPECT_EQ(ev[0]["text"], "setpoint link lost (newest 0.25 s old): hovering at 1 2 3");
  EXPECT_DOUBLE_EQ(ev[1]["t_s"].get<double>(), 15.0);
}

TEST(FollowReport, DistancesFromTheStation) {
  std::vector<TruthPoint> truth;
  for (int k = 0; k <= 100; ++k) truth.push_back({k * 100'000'000LL, {k < 50 ? 0.1 * k : 5.0 - 0.02 * (k - 50), 0, 0}});
  const nlohmann::json events = nlohmann::json::array({{{"t_s", 3.0}, {"text", "setpoint link lost (newest 0.25 s old)"}}});
  const auto g = ground_report(truth, events, {-10, 0, 0}, 0);
  EXPECT_NEAR(g["distance_at_setpoint_loss_m"].get<double>(), 13.0, 1e-9);
  EXPECT_NEAR(g["max_distance_m"].get<double>(), 15.0, 1e-9);
  EXPECT_NEAR(g["final_distance_m"].get<double>(), 14.0, 1e-9);
  EXPECT_EQ(g["distance_series"].size(), 101u);
  const auto none = ground_report(truth, nlohmann::json::array(), {0, 0, 0}, 0);
  EXPECT_EQ(none["distance_at_setpoint_loss_m"].get<double>(), -1.0);
}
