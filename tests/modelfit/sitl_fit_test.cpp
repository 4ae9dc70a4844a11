// Closed loop through the real stack: flight-sitl flies a mission in lockstep with a truth plant
// that has an effect the controller was not designed for, flight-recorder records it, and the
// diagnosis of the recording against the nominal model names the effect (cases 1 to 5 of the
// issue's suite, and more of the catalogue).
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
std::string fly(const fm::VehicleModel& truth, const std::string& name, int seed = 1,
                const std::string& mission = std::string(FLIGHT_SOURCE_DIR) + "/tests/modelfit/fit_mission.yaml") {
  const auto dir = fs::temp_directory_path() / ("flight-fit-sitl-" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto model = (dir / "truth.yaml").string();
  std::ofstream(model) << fm::format_vehicle_model(truth);
  const auto file = (dir / "flight.mcap").string();
  const pid_t sitl = flight::test::spawn(
      {kBin + "flight-sitl", "--lockstep", "-q", "--mission", mission,
       "--model", model, "--seed", std::to_string(seed), "--record", file, "--run-dir", (dir / "run").string()},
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
  std::map<std::string, std::map<std::string, double>> expected;  // effect -> parameter -> truth
  // The state from flight/state_estimate (1 mm mocap noise, through the estimator), not the
  // simulator's truth: what a real vehicle's recording has.
  bool estimate = false;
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
  mf::McapSourceOptions src;
  src.use_estimate = c.estimate;
  ASSERT_EQ(mf::load_mcap(file, src, log), "");
  EXPECT_GT(log.size(), 1000u);
  if (c.estimate && truth.effects.rotor_drag.enabled) {
    // Concealed below the mocap noise: what drag moves the vehicle in one sample, at the
    // flight's fastest, is a small fraction of the 1 mm noise of each mocap sample.
    mf::FlightLog t;
    ASSERT_EQ(mf::load_mcap(file, {}, t), "");
    double a_max = 0.0;
    for (const auto& v : t.velocity) a_max = std::max(a_max, truth.effects.rotor_drag.dx_per_s * v.head<2>().norm());
    const double h = t.t[1] - t.t[0];
    std::printf("drag: largest acceleration %.3f m/s^2, %.2g m per sample\n", a_max, 0.5 * a_max * h * h);
    EXPECT_LT(0.5 * a_max * h * h, 0.01 * 0.001);
  }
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
  std::map<std::string, const mf::NamedEffect*> named;
  for (const auto& e : d.effects) named[e.name] = &e;
  ASSERT_EQ(named.size(), c.expected.size()) << "named other effects than the truth plant has";
  for (const auto& [effect, params] : c.expected) {
    ASSERT_TRUE(named.count(effect)) << effect << " not named";
    for (const auto& [k, v] : params) EXPECT_NEAR(named[effect]->params.at(k), v, 0.15 * std::abs(v)) << effect << "." << k;
  }
  EXPECT_GE(d.improvement, 0.5);
  // One row of the suite table (tests/modelfit/suite_table.sh): case, concealment, named, truth/fit, improvement.
  std::string names, params;
  for (const auto& e : d.effects) names += (names.empty() ? "" : " ") + e.name;
  for (const auto& [effect, truth_params] : c.expected)
    for (const auto& [k, v] : truth_params) {
      char b[128];
      const auto it = named.find(effect);
      if (it != named.end() && it->second->params.count(k))
        std::snprintf(b, sizeof b, "%s=%.4g/%.4g ", k.c_str(), v, it->second->params.at(k));
      else std::snprintf(b, sizeof b, "%s=%.4g/- ", k.c_str(), v);
      params += b;
    }
  std::printf("SUITE|stack_%s|%s|%s|%s|%.3f\n", c.name.c_str(), c.estimate ? "through the stack, state from the estimator" : "through the stack",
              names.empty() ? "(none)" : names.c_str(), params.c_str(), d.improvement);
  if (!HasFailure()) fs::remove_all(fs::path(file).parent_path());  // keep a failed flight's logs
}

INSTANTIATE_TEST_SUITE_P(
    Stack, SitlFit,
    ::testing::Values(
        // Case 1 of the issue: a 10 % thrust loss the position loop's integrator hides.
        StackCase{"thrust_loss", [](fm::ModelEffects& e) { e.thrust_scale = {true, 0.9}; }, {{"thrust_scale", {{"scale", 0.9}}}}},
        // Case 2: ground effect, acting only during take-off and landing.
        StackCase{"ground_effect", [](fm::ModelEffects& e) { e.ground_effect = {true, 0.15}; },
                  {{"ground_effect", {{"rotor_radius_m", 0.15}}}}},
        // Case 3: rotor drag seen through the estimator, its per-sample effect far below the mocap
        // noise.
        StackCase{"rotor_drag_through_the_estimator", [](fm::ModelEffects& e) { e.rotor_drag = {true, 0.4, 0.4, 0.2}; },
                  {{"rotor_drag", {{"dx_per_s", 0.4}, {"dy_per_s", 0.4}, {"dz_per_s", 0.2}}}}, true},
        // Case 4: lag alone and delay alone.
        StackCase{"motor_lag", [](fm::ModelEffects& e) { e.motor_lag = {true, 0.05, 0.05}; },
                  {{"motor_lag", {{"tau_up_s", 0.05}, {"tau_down_s", 0.05}}}}},
        StackCase{"transport_delay", [](fm::ModelEffects& e) { e.transport_delay = {true, 0.02}; },
                  {{"transport_delay", {{"delay_s", 0.02}}}}},
        // Case 5: two at once, one hidden by the integrator, the other by the estimator.
        StackCase{"thrust_loss_and_rotor_drag",
                  [](fm::ModelEffects& e) {
                    e.thrust_scale = {true, 0.9};
                    e.rotor_drag = {true, 0.4, 0.4, 0.2};
                  },
                  {{"thrust_scale", {{"scale", 0.9}}}, {"rotor_drag", {{"dx_per_s", 0.4}, {"dy_per_s", 0.4}, {"dz_per_s", 0.2}}}},
                  true},
        // A weak motor the controller's loops compensate: the track is held, the commands show it.
        StackCase{"weak_motor", [](fm::ModelEffects& e) { e.weak_motor = {true, 2, 0.9}; },
                  {{"weak_motor", {{"motor", 2.0}, {"gain", 0.9}}}}},
        // Battery sag: a slow loss of speed per command, absorbed by the integrator as it grows.
        StackCase{"battery_sag", [](fm::ModelEffects& e) { e.battery_sag = {true, 0.3, 11.1, 0.7}; },
                  {{"battery_sag", {{"loss_per_ah", 0.3}}}}},
        // A payload: the integrator hides it as it hides a thrust loss, but it also changes how
        // the vehicle accelerates for a given force.
        StackCase{"mass_error", [](fm::ModelEffects& e) { e.mass_error = {true, 0.1}; }, {{"mass_error", {{"payload_kg", 0.1}}}}},
        // An offset centre of gravity: the attitude loop's integrators hold the vehicle level.
        StackCase{"cog_offset", [](fm::ModelEffects& e) { e.cog_offset = {true, 0.01, -0.006}; },
                  {{"cog_offset", {{"x_m", 0.01}, {"y_m", -0.006}}}}},
        // Rotor inertia: a yaw torque only while the rotors speed up or slow down.
        StackCase{"rotor_gyro", [](fm::ModelEffects& e) { e.rotor_gyro = {true, 6e-5}; },
                  {{"rotor_gyro", {{"rotor_inertia_kgm2", 6e-5}}}}},
        // A steady wind with gusts on a vehicle with rotor drag: the controller leans into it.
        StackCase{"wind_and_rotor_drag",
                  [](fm::ModelEffects& e) {
                    e.rotor_drag = {true, 0.4, 0.4, 0.2};
                    e.wind = {true, 1.0, -0.6, 0.0, 0.0, 2.0, 3};
                  },
                  {{"rotor_drag", {{"dx_per_s", 0.4}, {"dy_per_s", 0.4}, {"dz_per_s", 0.2}}},
                   {"wind", {{"vx_mps", 1.0}, {"vy_mps", -0.6}}}}}),
    [](const ::testing::TestParamInfo<StackCase>& p) { return p.param.name; });

namespace {

// Flights of the nominal plant on `mission`, seeds 1..seeds, each diagnosed from the truth and
// from the estimate: nothing may be named. `tag` names the suite rows.
void expect_nothing_missing(const std::string& mission, int seeds, const std::string& tag, const std::string& concealment) {
  fm::VehicleModel nominal;
  ASSERT_EQ(fm::load_vehicle_model(kNominal, nominal), "");
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto file = fly(nominal, tag + "-" + std::to_string(seed), seed, mission);
    ASSERT_FALSE(file.empty()) << "seed " << seed;
    for (const bool estimate : {false, true}) {
      mf::FlightLog log;
      mf::McapSourceOptions src;
      src.use_estimate = estimate;
      ASSERT_EQ(mf::load_mcap(file, src, log), "");
      mf::Diagnosis d;
      ASSERT_EQ(mf::diagnose(log, nominal, {}, d), "");
      std::string named, refused;
      for (const auto& e : d.effects) named += e.name + " ";
      for (const auto& c : d.candidates)
        if (c.rule == "implausible" || c.rule == "noise_margin" || c.rule == "channel_worse") refused += c.name + " (" + c.rule + ") ";
      EXPECT_FALSE(d.missing_physics) << "seed " << seed << (estimate ? " (estimate)" : " (truth)") << " named: " << named;
      std::printf("SUITE|stack_%s_seed_%d%s|%s|%s|%s|-\n", tag.c_str(), seed, estimate ? "_estimate" : "", concealment.c_str(),
                  named.empty() ? "(none)" : named.c_str(), refused.empty() ? "-" : refused.c_str());
    }
    if (!::testing::Test::HasFailure()) fs::remove_all(fs::path(file).parent_path());
  }
}

}  // namespace

TEST(SitlFitNominal, NominalPlantHasNoMissingPhysicsOverTenSeeds) {
  // Case 6: nothing left out, ten flights with their own noise, each diagnosed from the plant's
  // truth and from the estimator's state: "no missing physics" every time.
  expect_nothing_missing(std::string(FLIGHT_SOURCE_DIR) + "/tests/modelfit/fit_mission.yaml", 10, "none",
                         "no effect in the truth plant");
}

TEST(SitlFitNominal, YawStepsAreNoMissingPhysics) {
  // The nominal plant on a mission with yaw steps: from the truth, the replay leaves a small yaw
  // torque while the rotors change speed, which rotor_gyro fits with J_r ~ 1.4e-8 kg m^2 (with
  // BIC, cross-validation and z all in favour). A rotor of this vehicle has 4e-7 to 6e-4: the
  // plausibility rule refuses it (the suite row lists it as refused). From the estimate and the
  // IMU nothing comes close.
  expect_nothing_missing(std::string(FLIGHT_SOURCE_DIR) + "/tests/modelfit/fit_yaw_mission.yaml", 2, "yaw_none",
                         "no effect in the truth plant, yaw steps");
}
