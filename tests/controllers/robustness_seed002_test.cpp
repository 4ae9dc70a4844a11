// Seed 002's robustness study on the nonlinear Table I helicopter (services/design/
// robustness_seed002.hpp): the qualitative conclusions, with margins so that they do not hang on
// the last digit. A small Monte Carlo (8 plants) keeps it short; the command's default is 30.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "robustness_seed002.hpp"

namespace fd = flight::design;
using fd::HeliController;

namespace {

fd::RobustnessSettings settings() {
  fd::RobustnessSettings s;
  s.samples = 8;
  return s;
}

const std::vector<fd::RobustnessRow>& study() {
  static const std::vector<fd::RobustnessRow> rows = fd::robustness_study(settings());
  return rows;
}

const fd::RobustnessRow& row(HeliController c, bool pitch) {
  for (const auto& r : study())
    if (r.controller == c && r.pitch_axis == pitch) return r;
  throw std::logic_error("no row");
}

// Ours follows both steps on every varied plant, with noise, and recovers from the pulse fast.
TEST(Seed002Robustness, OursStaysStableUnderTwentyPercentAndRecovers) {
  for (const bool pitch : {true, false}) {
    const auto& r = row(HeliController::ours, pitch);
    EXPECT_TRUE(r.clean.follows) << pitch;
    EXPECT_TRUE(r.noisy.follows) << pitch;
    EXPECT_EQ(r.follows, static_cast<int>(r.varied.size())) << pitch;
    EXPECT_EQ(r.recovery_s.defined, static_cast<int>(r.varied.size())) << pitch;
    EXPECT_LT(r.recovery_s.max, pitch ? 1.0 : 0.8) << pitch;  // 0.73 and 0.57 s over 30 plants
    EXPECT_LT(r.iae_step.max, pitch ? 1.0 : 0.8) << pitch;
    EXPECT_LT(r.noisy.max_command_v, 30.0) << pitch;  // within the amplifier, plus the trim
  }
}

// The paper's pitch PIDs work on Table I's pitch: the optimal PID even under noise and +-20 %
// (the pulse never leaves the 2 % band), the proposed one only without noise: its derivative
// gain (Kd / N = 5e5 V/rad) turns 0.5 mrad of noise into a saturated, chattering command.
TEST(Seed002Robustness, PapersPitchControllers) {
  const auto& opt = row(HeliController::optimal_pid, true);
  EXPECT_TRUE(opt.noisy.follows);
  EXPECT_EQ(opt.follows, static_cast<int>(opt.varied.size()));
  EXPECT_LT(opt.noisy.peak_deviation_rad, 0.02 * 0.2);
  const auto& prop = row(HeliController::proposed, true);
  EXPECT_TRUE(prop.clean.follows);
  EXPECT_LT(prop.clean.recovery_s, 0.1);
  EXPECT_GT(prop.noisy.iae_step, 3.0 * prop.clean.iae_step);
  EXPECT_LT(prop.follows, static_cast<int>(prop.varied.size()) / 2 + 1);
  // Without noise the +-20 % plants do not upset it.
  fd::RobustnessSettings quiet = settings();
  quiet.noise_rad = 0.0;
  for (const auto& m : fd::seed002_varied_plants(quiet))
    EXPECT_TRUE(fd::fly_heli(HeliController::proposed, true, m, quiet, false, 0).follows);
}

// The standard H-infinity pitch controller has a zero at s = 0: no integral action at all, so
// the trim's mismatch with gravity away from pitch 0 makes pitch drift; none of the runs follow.
// On yaw only ours follows: the paper's yaw gains are for its model (18), not Table I's.
TEST(Seed002Robustness, WhatDoesNotFollowOnTableI) {
  const auto& h = row(HeliController::hinf, true);
  EXPECT_FALSE(h.clean.follows);
  EXPECT_EQ(h.follows, 0);
  for (const HeliController c : {HeliController::proposed, HeliController::optimal_pid, HeliController::hinf}) {
    const auto& y = row(c, false);
    EXPECT_FALSE(y.clean.follows) << fd::heli_controller_name(c);
    EXPECT_EQ(y.follows, 0) << fd::heli_controller_name(c);
    EXPECT_GT(y.clean.iae_step, 5.0 * row(HeliController::ours, false).clean.iae_step);
  }
}

// IAE order on pitch: without noise optimal PID <= proposed < ours < H-infinity (the paper has the
// proposed first); with noise optimal PID < ours < proposed.
TEST(Seed002Robustness, PitchIaeOrdering) {
  const double opt = row(HeliController::optimal_pid, true).clean.iae_step;
  const double prop = row(HeliController::proposed, true).clean.iae_step;
  const double ours = row(HeliController::ours, true).clean.iae_step;
  const double hinf = row(HeliController::hinf, true).clean.iae_step;
  EXPECT_LT(opt, prop * 1.05);
  EXPECT_LT(prop, ours);
  EXPECT_LT(ours, hinf);
  EXPECT_LT(row(HeliController::optimal_pid, true).noisy.iae_step, row(HeliController::ours, true).noisy.iae_step);
  EXPECT_LT(row(HeliController::ours, true).noisy.iae_step, row(HeliController::proposed, true).noisy.iae_step);
}

TEST(Seed002Robustness, FlightDesignRobustnessWritesJsonAndPlot) {
  const auto dir = std::filesystem::temp_directory_path() / ("flight-design-robust-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto r = flight::test::run({FLIGHT_DESIGN, "robustness", "--samples", "2", "--json", (dir / "r.json").string(),
                                    "--plot", (dir / "r.svg").string()},
                                   (dir / "out.txt").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ours (LPF-PID)"), std::string::npos);
  std::ifstream f(dir / "r.json");
  const auto j = nlohmann::json::parse(f, nullptr, false);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["pitch"].size(), 4u);
  EXPECT_EQ(j["yaw"]["ours (LPF-PID)"]["varied"]["runs"].get<int>(), 2);
  EXPECT_TRUE(j["yaw"]["ours (LPF-PID)"]["nominal_noise"]["follows"].get<bool>());
  std::ifstream svg(dir / "r.svg");
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<polyline"), std::string::npos);
  EXPECT_NE(text.find("standard H-inf"), std::string::npos);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
