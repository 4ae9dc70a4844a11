// Seed 000 in `flight-design papers` (services/design/papers_seed000.hpp): the Ziegler-Nichols
// gains and the identification means it prints, which we reproduce, and the ultimate gain and
// step figures of its speed and position loops with the exact 0.7 s delay, which it does not
// print (Kcr, Tcr) or print at all (the step figures).
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "flight/control/step_metrics.hpp"
#include "papers_seed000.hpp"

namespace fd = flight::design;
namespace fc = flight::control;

namespace {

std::map<std::string, fd::PaperRow> rows() {
  std::map<std::string, fd::PaperRow> m;
  for (auto& r : fd::seed000_rows()) m[r.key] = r;
  return m;
}
const std::map<std::string, fd::PaperRow> kRows = rows();

double ours(const std::string& key) { return kRows.at(key).ours.at(0); }
double paper(const std::string& key) { return kRows.at(key).paper.at(0); }

TEST(Seed000, ExactlyTheListedKeysEachWithANote) {
  const std::set<std::string> want = {"zn.kp", "zn.ti", "zn.td", "table1.ka_mean", "table2.ks_mean",
                                      "table2.taus_mean", "table2.l_mean", "speed_loop.ultimate_gain",
                                      "speed_loop.ultimate_period_s", "speed_loop.step.overshoot_pct",
                                      "speed_loop.step.rise_s", "speed_loop.step.settling_s",
                                      "position_loop.step.overshoot_pct", "position_loop.step.rise_s",
                                      "position_loop.step.settling_s"};
  std::set<std::string> got;
  for (const auto& [k, r] : kRows) {
    got.insert(k);
    EXPECT_FALSE(r.note.empty()) << k;
    ASSERT_EQ(r.ours.size(), 1u) << k;
    EXPECT_TRUE(std::isfinite(r.ours[0])) << k;
  }
  EXPECT_EQ(got, want);
}

TEST(Seed000, ZieglerNicholsGainsAsPrinted) {
  EXPECT_NEAR(ours("zn.kp"), paper("zn.kp"), 1e-12);
  EXPECT_NEAR(ours("zn.ti"), paper("zn.ti"), 1e-12);
  EXPECT_NEAR(ours("zn.td"), 0.3125, 1e-12);
  EXPECT_NEAR(ours("zn.td"), paper("zn.td"), 0.005);  // printed to two decimals
}

// The printed means follow from the printed rows, to the precision printed.
TEST(Seed000, TableMeansMatchTheirRowsAsRounded) {
  EXPECT_NEAR(ours("table1.ka_mean"), 18.8558, 1e-4);
  EXPECT_NEAR(ours("table1.ka_mean"), paper("table1.ka_mean"), 0.5);
  EXPECT_NEAR(ours("table2.ks_mean"), 11.6567, 1e-4);
  EXPECT_NEAR(ours("table2.ks_mean"), paper("table2.ks_mean"), 0.05);
  EXPECT_NEAR(ours("table2.taus_mean"), 1.5533, 1e-4);
  EXPECT_NEAR(ours("table2.taus_mean"), paper("table2.taus_mean"), 0.05);
  EXPECT_NEAR(ours("table2.l_mean"), 0.6967, 1e-4);
  EXPECT_NEAR(ours("table2.l_mean"), paper("table2.l_mean"), 0.05);
}

// Kcr, Tcr from the paper's own transfer functions are not its 0.4 and 2.5 s; a first-order Pade
// delay gives the gain but not the period, dropping the attitude loop comes closer in period only.
TEST(Seed000, UltimateGainWithTheExactDelayIsNotThePapers) {
  EXPECT_NEAR(ours("speed_loop.ultimate_gain"), 0.3368, 0.002);
  EXPECT_NEAR(ours("speed_loop.ultimate_period_s"), 2.684, 0.01);
  EXPECT_GT(std::abs(ours("speed_loop.ultimate_gain") - paper("speed_loop.ultimate_gain")), 0.05);
  const fd::Seed000Loops l = fd::seed000_loops();
  const fc::TransferFunction pade1 = {fc::poly_mul(l.speed_plant.num, {-0.35, 1.0}), fc::poly_mul(l.speed_plant.den, {0.35, 1.0})};
  const fc::UltimatePoint p = fc::ultimate_gain(pade1, 0.0);
  EXPECT_NEAR(p.gain, 0.4, 0.01);
  EXPECT_NEAR(p.period_s, 2.23, 0.02);
  const fc::UltimatePoint s = fc::ultimate_gain({{11.7}, {1.6, 1.0}}, 0.7);
  EXPECT_NEAR(s.gain, 0.363, 0.002);
  EXPECT_NEAR(s.period_s, 2.43, 0.01);
  // A_C is about 12/(s + 12): unity at DC.
  EXPECT_NEAR(l.attitude_closed.num[0] / l.attitude_closed.den.back(), 1.0, 1e-12);
}

// The Z-N PID around the true Kcr (0.24 is 71 % of 0.337) is stable but rings: 57 % overshoot.
TEST(Seed000, SpeedAndPositionStepFigures) {
  EXPECT_NEAR(ours("speed_loop.step.overshoot_pct"), 56.5, 1.5);
  EXPECT_NEAR(ours("speed_loop.step.rise_s"), 0.307, 0.01);
  EXPECT_NEAR(ours("speed_loop.step.settling_s"), 5.28, 0.2);
  EXPECT_NEAR(ours("position_loop.step.overshoot_pct"), 46.0, 1.5);
  EXPECT_NEAR(ours("position_loop.step.rise_s"), 0.686, 0.02);
  EXPECT_NEAR(ours("position_loop.step.settling_s"), 11.7, 0.4);
}

// Halving the step changes the figures by little: the delay is handled exactly, the rest to
// second order.
TEST(Seed000, StepFiguresConvergeInTheTimeStep) {
  const auto a = fc::step_metrics_about(fd::seed000_speed_step(0.24, 1.25, 0.31, 1e-3, 20.0), 1e-3, 1.0);
  const auto b = fc::step_metrics_about(fd::seed000_speed_step(0.24, 1.25, 0.31, 5e-4, 20.0), 5e-4, 1.0);
  EXPECT_NEAR(a.overshoot_pct, b.overshoot_pct, 0.1);
  EXPECT_NEAR(a.rise_s, b.rise_s, 2e-3);
  const auto y = fd::seed000_position_step(0.24, 1.25, 0.31, 0.7, 2.3, 0.28, 1e-3, 60.0);
  EXPECT_NEAR(y.back(), 1.0, 1e-3);
  // The speed loop does nothing before the delay has passed.
  const auto v = fd::seed000_speed_step(0.24, 1.25, 0.31, 1e-3, 1.0);
  EXPECT_EQ(v[690], 0.0);
  EXPECT_GT(v[800], 0.0);
}

TEST(Seed000, FlightDesignPapersHasSeed000) {
  const auto dir = std::filesystem::temp_directory_path() / ("flight-design-papers0-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto r = flight::test::run({FLIGHT_DESIGN, "papers", "--json", (dir / "p.json").string()}, (dir / "out.txt").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("speed_loop.ultimate_gain"), std::string::npos);
  std::ifstream f(dir / "p.json");
  const auto j = nlohmann::json::parse(f, nullptr, false);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["seed000"].size(), kRows.size());
  EXPECT_EQ(j["seed000"]["zn.kp"]["paper"].get<double>(), 0.24);
  EXPECT_TRUE(j["seed000"]["speed_loop.step.rise_s"]["paper"].is_null());
  EXPECT_NEAR(j["seed000"]["speed_loop.ultimate_period_s"]["ours"].get<double>(), 2.684, 0.01);
  std::filesystem::remove_all(dir);
}

}  // namespace
