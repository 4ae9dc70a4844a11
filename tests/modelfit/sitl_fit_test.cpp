// Closed loop through the real stack: flight-sitl flies a mission in lockstep with a truth plant
// that has an effect the controller was not designed for, flight-recorder records it, and the
// diagnosis of the recording against the nominal model names the effect. Case 1 of the issue: a
// 10 % thrust loss that the position loop's integrator hides (only the commands show it).
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <ostream>
#include <thread>

#include <gtest/gtest.h>

#include "child_process.hpp"
#include "diagnose.hpp"
#include "flight/model/vehicle_model.hpp"
#include "mcap_source.hpp"

namespace fs = std::filesystem;
namespace fm = flight::model;
namespace mf = flight::modelfit;

namespace {

const std::string kBin = std::string(FLIGHT_BINARY_DIR) + "/bin/";
const std::string kNominal = std::string(FLIGHT_SOURCE_DIR) + "/deploy/models/quadrotor.yaml";

int wait_exit(pid_t pid, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  while (waitpid(pid, &st, WNOHANG) == 0) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

// Flies the truth model and returns the recording's path.
std::string fly(const fm::VehicleModel& truth, const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("flight-fit-sitl-" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto model = (dir / "truth.yaml").string();
  std::ofstream(model) << fm::format_vehicle_model(truth);
  const auto file = (dir / "flight.mcap").string();
  const pid_t sitl = flight::test::spawn(
      {kBin + "flight-sitl", "--lockstep", "-q", "--mission", std::string(FLIGHT_SOURCE_DIR) + "/tests/modelfit/fit_mission.yaml",
       "--model", model, "--record", file, "--run-dir", (dir / "run").string()},
      (dir / "sitl.log").string());
  EXPECT_GT(sitl, 0);
  const int rc = wait_exit(sitl, 400);
  EXPECT_EQ(rc, 0) << flight::test::slurp((dir / "sitl.log").string());
  return rc == 0 ? file : "";
}

}  // namespace

struct StackCase {
  std::string name;
  std::function<void(fm::ModelEffects&)> set;
  std::string effect;
  std::map<std::string, double> expected;
};

void PrintTo(const StackCase& c, std::ostream* os) { *os << c.name; }

class SitlFit : public ::testing::TestWithParam<StackCase> {};

TEST_P(SitlFit, EffectInTheTruthPlantIsNamed) {
  const auto& c = GetParam();
  fm::VehicleModel truth;
  ASSERT_EQ(fm::load_vehicle_model(kNominal, truth), "");
  const fm::VehicleModel nominal = truth;
  c.set(truth.effects);
  const auto file = fly(truth, c.name);
  ASSERT_FALSE(file.empty());
  mf::FlightLog log;
  ASSERT_EQ(mf::load_mcap(file, {}, log), "");
  EXPECT_GT(log.size(), 1000u);
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(log, nominal, {}, d), "");
  for (const auto& e : d.effects)
    for (const auto& [k, v] : e.params) std::printf("%s.%s = %.5g +- %.2g\n", e.name.c_str(), k.c_str(), v, e.stderr_.at(k));
  for (const auto& m : d.mismatch)
    std::printf("mismatch %s: %zu segments, %.0f %%, %s\n", m.channel.c_str(), m.segments.size(), 100 * m.fraction, m.regime.c_str());
  std::printf("improvement %.3f\n", d.improvement);
  for (const auto& k : d.candidates)
    std::printf("cand r%d %-16s bic %.1f cv %.1f worse %d win %.3f z %.1f %s\n", k.round, k.name.c_str(), k.bic_gain, k.cv_gain,
                k.blocks_worse, k.window_gain, k.max_z, k.note.c_str());
  ASSERT_EQ(d.effects.size(), 1u);
  EXPECT_EQ(d.effects[0].name, c.effect);
  for (const auto& [k, v] : c.expected) EXPECT_NEAR(d.effects[0].params.at(k), v, 0.15 * std::abs(v)) << k;
  EXPECT_GE(d.improvement, 0.5);
  if (!HasFailure()) fs::remove_all(fs::path(file).parent_path());  // keep a failed flight's logs
}

INSTANTIATE_TEST_SUITE_P(
    Stack, SitlFit,
    ::testing::Values(
        // Case 1 of the issue: a 10 % thrust loss the position loop's integrator hides.
        StackCase{"thrust_loss", [](fm::ModelEffects& e) { e.thrust_scale = {true, 0.9}; }, "thrust_scale", {{"scale", 0.9}}},
        // Case 2: ground effect, acting only during take-off and landing.
        StackCase{"ground_effect", [](fm::ModelEffects& e) { e.ground_effect = {true, 0.15}; }, "ground_effect",
                  {{"rotor_radius_m", 0.15}}},
        // Case 4: lag alone and delay alone.
        StackCase{"motor_lag", [](fm::ModelEffects& e) { e.motor_lag = {true, 0.05, 0.05}; }, "motor_lag",
                  {{"tau_up_s", 0.05}, {"tau_down_s", 0.05}}},
        StackCase{"transport_delay", [](fm::ModelEffects& e) { e.transport_delay = {true, 0.02}; }, "transport_delay",
                  {{"delay_s", 0.02}}},
        // A weak motor the controller's loops compensate: the track is held, the commands show it.
        StackCase{"weak_motor", [](fm::ModelEffects& e) { e.weak_motor = {true, 2, 0.9}; }, "weak_motor",
                  {{"motor", 2.0}, {"gain", 0.9}}},
        // Battery sag: a slow loss of speed per command, absorbed by the integrator as it grows.
        StackCase{"battery_sag", [](fm::ModelEffects& e) { e.battery_sag = {true, 0.3, 11.1, 0.7}; }, "battery_sag",
                  {{"loss_per_ah", 0.3}}}),
    [](const ::testing::TestParamInfo<StackCase>& p) { return p.param.name; });

TEST(SitlFitNominal, NominalPlantHasNoMissingPhysics) {
  fm::VehicleModel nominal;
  ASSERT_EQ(fm::load_vehicle_model(kNominal, nominal), "");
  const auto file = fly(nominal, "nominal");
  ASSERT_FALSE(file.empty());
  mf::FlightLog log;
  ASSERT_EQ(mf::load_mcap(file, {}, log), "");
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(log, nominal, {}, d), "");
  std::string named;
  for (const auto& e : d.effects) named += e.name + " ";
  EXPECT_FALSE(d.missing_physics) << named;
  if (!HasFailure()) fs::remove_all(fs::path(file).parent_path());
}
