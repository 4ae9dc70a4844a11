// Seeds 001 and 004 in `flight-design papers` (services/design/papers_seed001_004.hpp): the
// numbers the papers print, and the delay margins seed 001 does not print, cross-checked between
// the continuous and the discrete computation.
#include <unistd.h>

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
  const auto rows = flight::design::seed004_rows();
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0].key, "path_loss.max_range_m");
  EXPECT_NEAR(rows[0].ours[0], 891.3, 0.1);  // 10^(118/40)
  EXPECT_NEAR(rows[0].ours[0], rows[0].paper[0], 2.0);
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
  EXPECT_TRUE(j["seed004"]["packet_loss.threshold"]["ours"].is_null());
  EXPECT_EQ(j["seed004"]["packet_loss.threshold"]["paper"].get<double>(), 0.5);
  EXPECT_TRUE(j.contains("seed002"));
  std::filesystem::remove_all(dir);
}

}  // namespace
