// Seed 002's numbers (Mohammed, Mary): the linearisation of Table I, the decoupled plants it
// gives, and Tables II-III's step figures from the printed models (17)-(18) and gains, each
// against the paper with the interpretation that reproduces it, or the reason none does.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "flight/control/heli2dof_lpf_pid.hpp"
#include "flight/model/heli2dof.hpp"
#include "papers_seed002.hpp"

namespace fd = flight::design;

namespace {

std::map<std::string, fd::PaperRow> rows() {
  std::map<std::string, fd::PaperRow> m;
  for (auto& r : fd::seed002_rows()) m[r.key] = r;
  return m;
}

double ours(const std::map<std::string, fd::PaperRow>& m, const std::string& key) {
  const auto it = m.find(key);
  if (it == m.end() || it->second.ours.empty()) {
    ADD_FAILURE() << "no row " << key;
    return NAN;
  }
  return it->second.ours[0];
}

const char* const kStepKeys[] = {"overshoot_pct", "rise_s", "settling_s"};

TEST(Seed002, EveryNumberOfTheListHasARowWithANote) {
  const auto m = rows();
  std::vector<std::string> keys = {"linearised.a33", "linearised.a44", "linearised.b",
                                   "decoupled_from_table.pitch.gain", "decoupled_from_table.pitch.pole",
                                   "decoupled_from_table.yaw.gain", "decoupled_from_table.yaw.pole"};
  for (const char* c : {"proposed", "optimal_pid", "hinf"})
    for (const char* axis : {"pitch", "yaw"})
      for (const char* k : kStepKeys) keys.push_back(std::string(c) + "." + axis + ".step." + k);
  for (const auto& k : keys) {
    ASSERT_TRUE(m.count(k)) << k;
    EXPECT_FALSE(m.at(k).note.empty()) << k;
    EXPECT_FALSE(m.at(k).ours.empty()) << k;
  }
  EXPECT_EQ(m.at("linearised.b").ours.size(), 4u);
}

TEST(Seed002, LinearisationAndDecoupledPlantsFromTableI) {
  const auto m = rows();
  EXPECT_NEAR(ours(m, "linearised.a33"), -9.3040, 1e-4);
  EXPECT_NEAR(ours(m, "linearised.a44"), -3.4951, 1e-4);
  const auto& b = m.at("linearised.b").ours;
  EXPECT_NEAR(b[0], 2.3725, 1e-4);
  EXPECT_NEAR(b[1], 0.06978, 1e-5);
  EXPECT_NEAR(b[2], 0.23081, 1e-5);
  EXPECT_NEAR(b[3], 0.79134, 1e-5);
  EXPECT_NEAR(ours(m, "decoupled_from_table.pitch.gain"), 2.3521, 1e-4);
  EXPECT_NEAR(ours(m, "decoupled_from_table.yaw.gain"), 0.78455, 1e-5);
  // The paper's (17) has a double pole at -14.76 (s^2 + 29.52 s + 217.9), not Table I's -9.30.
  EXPECT_GT(std::abs(ours(m, "decoupled_from_table.pitch.pole") - (-14.76)), 5.0);
}

// Eq. 24 claims gamma < 1; the printed gains, weights (25)-(27) and models give about 100,
// from W3 T near 1000 rad/s.
TEST(Seed002, ProposedGainsDoNotMeetTheirOwnMixedSensitivityBound) {
  for (const bool pitch : {true, false}) {
    double at = 0.0;
    const double gamma = fd::seed002_gamma(fd::Seed002Controller::proposed, pitch, &at);
    EXPECT_GT(gamma, 50.0) << pitch;
    EXPECT_GT(at, 300.0) << pitch;
    EXPECT_LT(at, 3000.0) << pitch;
  }
  const auto m = rows();
  EXPECT_NEAR(ours(m, "proposed.pitch.gamma"), fd::seed002_gamma(fd::Seed002Controller::proposed, true), 1e-12);
}

// Our fixed-structure tuning with the printed weights lowers gamma from its start by a large
// factor and keeps the loop stable, but not below 1: on these models and weights an LPF-PID
// meets (24) nowhere we found.
TEST(Seed002, HinfTuningOfTheLpfPidWithThePrintedWeights) {
  for (const bool pitch : {true, false}) {
    const fd::HinfTuning t = fd::seed002_tuned(pitch);
    EXPECT_TRUE(t.stable) << pitch << " " << t.message;
    EXPECT_LT(t.gamma, 0.5 * t.gamma_start) << pitch << " " << t.message;
    EXPECT_GT(t.gamma, 1.0) << pitch;
    EXPECT_LT(t.gamma, 2.0) << pitch;
    std::printf("%s: gamma %.3f -> %.3f (Kp %.4g Ki %.4g Kd %.4g N %.4g Tf %.3g)\n", pitch ? "pitch" : "yaw",
                t.gamma_start, t.gamma, t.params.kp, t.params.ki, t.params.kd, t.params.n_s, t.params.tf_s);
  }
}

TEST(Seed002, ProposedLpfPidHasNoOvershootAsPrintedButIsSlower) {
  const auto m = rows();
  for (const char* axis : {"pitch", "yaw"}) {
    const std::string p = std::string("proposed.") + axis + ".step.";
    EXPECT_LT(ours(m, p + "overshoot_pct"), 0.1) << axis;
    for (const char* k : {"rise_s", "settling_s"}) {
      const double paper = m.at(p + k).paper[0], us = ours(m, p + k);
      EXPECT_GT(us, paper) << p + k;
      EXPECT_LT(us, 1.35 * paper) << p + k;
    }
  }
}

TEST(Seed002, OptimalPidPitchReproducesTableIIWithNAsAFilterCoefficient) {
  const auto m = rows();
  for (const char* k : kStepKeys) {
    const std::string key = std::string("optimal_pid.pitch.step.") + k;
    EXPECT_NEAR(ours(m, key), m.at(key).paper[0], 0.03 * m.at(key).paper[0]) << key;
  }
  // The other reading of N (a time constant, as for the proposed controller) does not.
  const double dt = 1e-5;
  const auto y = fd::seed002_step(fd::Seed002Controller::optimal_pid_n_as_time_constant, true, dt, 3.0);
  EXPECT_GT(flight::control::step_metrics(y, dt).overshoot_pct, 40.0);
}

TEST(Seed002, OptimalPidYawGainsCannotBeTheOnesOfTableIII) {
  for (auto c : {fd::Seed002Controller::optimal_pid, fd::Seed002Controller::optimal_pid_n_as_time_constant}) {
    const auto y = fd::seed002_step(c, false, 1e-4, 5.0);
    EXPECT_LT(y.back(), 0.1);
  }
  const auto m = rows();
  for (const char* k : kStepKeys) EXPECT_TRUE(std::isnan(ours(m, std::string("optimal_pid.yaw.step.") + k)));
}

TEST(Seed002, HinfPitchSettlesAtItsDcGainAndOvershootsOneAsPrinted) {
  // K has a zero at s = 0 that cancels G's integrator: L(0) = G(s)K(s)|s->0 is finite.
  const double g0 = 13.64 / 217.9;                               // s G(s) at 0
  const double k0 = 3.59e6 * 42.31 * 21.0 / (14.76 * 25.0 * 4.304e4);  // K(s)/s at 0
  const double dc = g0 * k0 / (1.0 + g0 * k0);
  const double dt = 1e-5;
  const auto y = fd::seed002_step(fd::Seed002Controller::hinf, true, dt, 10.0);
  EXPECT_NEAR(y.back(), dc, 1e-3);
  double peak = 0.0;
  for (double v : y) peak = std::max(peak, v);
  EXPECT_NEAR((peak - 1.0) * 100.0, 43.5204, 1.0);  // Table II's Mp, read against 1
  const auto m = rows();
  EXPECT_NEAR(ours(m, "hinf.pitch.step.rise_s"), 0.0115, 0.0005);
  EXPECT_NEAR(ours(m, "hinf.yaw.step.settling_s"), 0.0838, 0.02 * 0.0838);  // Table III
}

// The proposed gains on the nonlinear Table I helicopter (eq. 1-4, decoupled by eq. 15-16, with
// the trim voltages fed forward), 0.2 rad steps at 10 kHz, the paper's error-form derivative:
// pitch follows without overshoot (the 24 V amplifier limit sets the pace: the printed gains ask
// for thousands of volts at the step), but yaw does not follow at all, because with Kp = 0.00353
// the yaw gains are a rate damper on Table I's yaw (0.78/(s(s + 3.5))): they rely on model (18),
// which has a zero almost on its pole pair and is not what Table I gives.
TEST(Seed002, ProposedGainsOnTheNonlinearTableIHelicopter) {
  const flight::model::Heli2DofModel m;
  const auto l = flight::model::linearise_heli2dof(m);
  const Eigen::Matrix2d b = l.B.bottomRows<2>();
  const double period = 1e-4;
  flight::control::Heli2DofLpfPid c({1.26e3, 0.000126, 112.0, 209e-6, 0.2e-3, 1.0}, {0.00353, 0.000216, 27.3, 463e-7, 1e-4, 1.0},
                                    flight::control::static_decoupler(b), l.trim_v, period);
  flight::model::Heli2DofPlant plant(m);
  std::vector<double> pitch, yaw;
  double max_cmd = 0.0;
  for (int k = 0; k < static_cast<int>(4.0 / period); ++k) {
    const double t = k * period;
    const Eigen::Vector2d u = c.update(t >= 0.5 ? 0.2 : 0.0, t >= 2.0 ? 0.2 : 0.0, plant.state()[0], plant.state()[1]);
    max_cmd = std::max(max_cmd, u.cwiseAbs().maxCoeff());
    plant.step(period, u);
    if (t >= 0.5 && t < 2.0) pitch.push_back(plant.state()[0]);
    if (t >= 2.0) yaw.push_back(plant.state()[1]);
  }
  const auto mp = flight::control::step_metrics(pitch, period, 0.2);
  EXPECT_NEAR(mp.final_value, 0.2, 0.002);
  EXPECT_LT(mp.overshoot_pct, 1.0);
  EXPECT_TRUE(mp.settled);
  EXPECT_GT(max_cmd, 1000.0);  // clipped to 24 V by the plant
  EXPECT_LT(std::abs(yaw.back()), 0.1);  // 2 s after a 0.2 rad yaw step: nowhere near it
  std::printf("nonlinear Table I plant, printed gains: pitch 0.2 rad step rise %.3f s, settling %.3f s, overshoot "
              "%.1f %%; yaw 2 s after a 0.2 rad step: %.3f rad; largest command %.0f V\n",
              mp.rise_s, mp.settling_s, mp.overshoot_pct, yaw.back(), max_cmd);
}

TEST(Seed002, FlightDesignPapersWritesTheJson) {
  const auto dir = std::filesystem::temp_directory_path() / ("flight-design-papers-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto r = flight::test::run({FLIGHT_DESIGN, "papers", "--json", (dir / "p.json").string()},
                                   (dir / "out.txt").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("optimal_pid.pitch.step.rise_s"), std::string::npos);
  std::ifstream f(dir / "p.json");
  const auto j = nlohmann::json::parse(f, nullptr, false);
  ASSERT_TRUE(j.is_object());
  const auto& s = j["seed002"];
  EXPECT_EQ(s.size(), rows().size());
  EXPECT_TRUE(s["linearised.b"]["ours"].is_array());
  EXPECT_TRUE(s["linearised.a33"]["paper"].is_null());
  EXPECT_NEAR(s["optimal_pid.pitch.step.overshoot_pct"]["paper"].get<double>(), 10.1429, 1e-9);
  EXPECT_TRUE(s["optimal_pid.yaw.step.rise_s"]["ours"].is_null());
  EXPECT_FALSE(s["hinf.pitch.step.settling_s"]["note"].get<std::string>().empty());
}

}  // namespace
