// Seeds 001 and 004 in `flight-design papers` (services/design/papers_seed001_004.hpp): the
// numbers the papers print, and the delay margins seed 001 does not print, cross-checked between
// the continuous and the discrete computation.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "flight/model/vehicle_model.hpp"
#include "papers_seed001_004.hpp"

namespace {

const flight::control::Poles kPoles = {-6.0, -6.2, -6.4, -6.6, -6.8, -7.0, -7.2, -7.4, -7.6};
const flight::control::Poles kObserver = {-20.0, -25.0, -30.0};
// Seed 001's Table I, as the default model file holds it.
Eigen::Vector3d model_inertia() {
  flight::model::VehicleModel m;
  EXPECT_EQ(flight::model::load_vehicle_model(FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml", m), "");
  return m.inertia_kgm2;
}
const Eigen::Vector3d kInertia = model_inertia();

TEST(Seed001, DelayMarginsOfTheAttitudeLoopAgreeBetweenContinuousAndDiscrete) {
  const double T = 0.035;
  const auto d = flight::control::design_attitude_observer(kInertia, kPoles, kObserver, T);
  const double dm = flight::design::seed001_continuous_delay_margin_s(d);
  // A ZOH at period T acts like T/2 of delay, the computation another T: the discrete loop with k
  // extra periods sees about (k + 1.5) T. It must stay stable for k up to the continuous margin.
  int extra = 0;
  while (extra < 10 && flight::design::seed001_discrete_spectral_radius(d, T, extra + 1) < 1.0) ++extra;
  EXPECT_LT((extra + 0.5) * T, dm) << "continuous margin " << dm << " s, discrete tolerates " << extra;
  EXPECT_GT((extra + 2.5) * T, dm) << "continuous margin " << dm << " s, discrete tolerates " << extra;
  // Poles between -6 and -7.6 rad/s cannot tolerate much more than ~1/6 s of loop delay.
  EXPECT_GT(dm, 0.02);
  EXPECT_LT(dm, 0.2);
  // Faster poles leave less room for delay.
  flight::control::Poles fast;
  for (const auto& p : kPoles) fast.push_back(2.0 * p);
  const auto df = flight::control::design_attitude_observer(kInertia, fast, kObserver, T);
  EXPECT_LT(flight::design::seed001_continuous_delay_margin_s(df), dm);
}

TEST(Seed001, DiscreteLoopUnstableWithEnoughDelay) {
  const auto d = flight::control::design_attitude_observer(kInertia, kPoles, kObserver, 0.035);
  EXPECT_LT(flight::design::seed001_discrete_spectral_radius(d, 0.035, 0), 1.0);
  EXPECT_GT(flight::design::seed001_discrete_spectral_radius(d, 0.035, 6), 1.0);
}

TEST(Seed004, PathLossRangeRow) {
  const auto rows = flight::design::seed004_rows(FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml");
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0].key, "path_loss.max_range_m");
  EXPECT_NEAR(rows[0].ours[0], 891.3, 0.1);  // 10^(118/40)
  EXPECT_NEAR(rows[0].ours[0], rows[0].paper[0], 2.0);
}

// Hold-last-value loss as a Markov jump linear system: the loop tolerates more loss the faster
// it runs (each lost sample holds the command for a shorter time); the paper's ~50 % lies
// between our 100 Hz and 50 Hz loops, and flightd's 500 Hz tolerates 90 %.
TEST(Seed004, PacketLossThresholdFallsWithTheLoopPeriod) {
  const std::string model = FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml";
  const double p500 = flight::design::seed004_loss_threshold(model, 0.002);
  const double p100 = flight::design::seed004_loss_threshold(model, 0.01);
  const double p50 = flight::design::seed004_loss_threshold(model, 0.02);
  EXPECT_NEAR(p500, 0.90, 0.02);
  EXPECT_GT(p100, 0.5);
  EXPECT_LT(p50, 0.5);
  EXPECT_GT(p500, p100);
  EXPECT_GT(p100, p50);
  // The paper's 50 % is reached at a 14.7 ms period (68 Hz).
  EXPECT_NEAR(flight::design::seed004_loss_threshold(model, 0.0147), 0.5, 0.01);
  EXPECT_TRUE(std::isnan(flight::design::seed004_loss_threshold("/nonexistent.yaml", 0.002)));
}

TEST(FlightDesign, PapersJsonHasSeeds001And004) {
  const auto dir = std::filesystem::temp_directory_path() / ("flight-design-papers14-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto r = flight::test::run({FLIGHT_DESIGN, "papers", "--json", (dir / "p.json").string()}, (dir / "out.txt").string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream f(dir / "p.json");
  const auto j = nlohmann::json::parse(f, nullptr, false);
  ASSERT_TRUE(j.is_object());
  EXPECT_NEAR(j["seed001"]["hover_speed_rad_s"]["ours"].get<double>(), 428.69, 0.01);
  EXPECT_EQ(j["seed001"]["attitude.closed_loop_poles"]["ours"].size(), 9u);
  EXPECT_TRUE(j["seed001"]["attitude.delay_margin_s"]["paper"].is_null());
  EXPECT_GT(j["seed001"]["attitude.delay_margin_s"]["ours"].get<double>(), 0.03);
  EXPECT_NEAR(j["seed004"]["packet_loss.threshold"]["ours"].get<double>(), 0.90, 0.02);
  EXPECT_EQ(j["seed004"]["packet_loss.threshold"]["paper"].get<double>(), 0.5);
  EXPECT_TRUE(j.contains("seed002"));
  std::filesystem::remove_all(dir);
}

}  // namespace
