// flight-fit on synthetic closed-loop flights: for each effect in the truth plant the diagnosis
// names that effect alone with parameters within 15 % and improves the held-out fit; without any
// effect it says "no missing physics" for every seed.
#include <cmath>
#include <functional>
#include <map>
#include <ostream>
#include <cstdio>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "diagnose.hpp"
#include "synthetic_flight.hpp"

namespace fm = flight::model;
namespace mf = flight::modelfit;

namespace {

using Params = std::map<std::string, double>;  // fitted parameter -> truth

struct Case {
  std::string name;
  fm::ModelEffects effects;
  std::map<std::string, Params> expected;  // effect name -> its parameters
  bool speeds = true;                      // rotor speeds recorded
  std::string concealment = "";            // how the flight hides the effect (for the suite table)
  double speed_scale = 1.0;                // of the flight's figure (quadratic drag needs speed to show)
};

// gtest names the case in test lists by this, not by its bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

fm::ModelEffects with(const std::function<void(fm::ModelEffects&)>& f) {
  fm::ModelEffects e;
  f(e);
  return e;
}

std::vector<Case> cases() {
  return {
      {"rotor_drag", with([](auto& e) { e.rotor_drag = {true, 0.4, 0.3, 0.2}; }),
       {{"rotor_drag", {{"dx_per_s", 0.4}, {"dy_per_s", 0.3}, {"dz_per_s", 0.2}}}}, true, "force per sample below the velocity noise's derivative"},
      {"motor_lag", with([](auto& e) { e.motor_lag = {true, 0.05, 0.08}; }),
       {{"motor_lag", {{"tau_up_s", 0.05}, {"tau_down_s", 0.08}}}}, true, "looks like transport_delay"},
      {"transport_delay", with([](auto& e) { e.transport_delay = {true, 0.03}; }), {{"transport_delay", {{"delay_s", 0.03}}}}, true, "looks like motor_lag"},
      {"thrust_scale", with([](auto& e) { e.thrust_scale = {true, 0.9}; }), {{"thrust_scale", {{"scale", 0.9}}}}, true, "10 % thrust loss hidden by the integrator"},
      {"mass_error", with([](auto& e) { e.mass_error = {true, 0.15}; }), {{"mass_error", {{"payload_kg", 0.15}}}}, true, "hidden by the integrator; looks like thrust_scale"},
      {"ground_effect", with([](auto& e) { e.ground_effect = {true, 0.12}; }),
       {{"ground_effect", {{"rotor_radius_m", 0.12}}}}, true, "only near take-off and landing"},
      // Without recorded rotor speeds lag and delay show only through the forces and torques, and
      // must still be told apart.
      {"motor_lag_commands_only", with([](auto& e) { e.motor_lag = {true, 0.06, 0.06}; }),
       {{"motor_lag", {{"tau_up_s", 0.06}, {"tau_down_s", 0.06}}}}, false, "no speeds recorded; looks like transport_delay"},
      {"transport_delay_commands_only", with([](auto& e) { e.transport_delay = {true, 0.04}; }),
       {{"transport_delay", {{"delay_s", 0.04}}}}, false, "no speeds recorded; looks like motor_lag"},
      // Two at once.
      {"rotor_drag_and_thrust_scale", with([](auto& e) {
         e.rotor_drag = {true, 0.4, 0.4, 0.2};
         e.thrust_scale = {true, 0.9};
       }),
       {{"rotor_drag", {{"dx_per_s", 0.4}, {"dy_per_s", 0.4}, {"dz_per_s", 0.2}}}, {"thrust_scale", {{"scale", 0.9}}}}, true, "two at once"},
      // The second part of the catalogue, each hidden in its own way.
      {"weak_motor", with([](auto& e) { e.weak_motor = {true, 2, 0.9}; }),
       {{"weak_motor", {{"motor", 2}, {"gain", 0.9}}}}, true,
       "integrators hold the track; only commands against measured speeds show it"},
      {"weak_motor_commands_only", with([](auto& e) { e.weak_motor = {true, 3, 0.88}; }),
       {{"weak_motor", {{"motor", 3}, {"gain", 0.88}}}}, false,
       "no speeds recorded: roll/pitch torque like cog_offset"},
      {"cog_offset_commands_only", with([](auto& e) { e.cog_offset = {true, 0.012, -0.008}; }),
       {{"cog_offset", {{"x_m", 0.012}, {"y_m", -0.008}}}}, false,
       "integrators hold the attitude; torque like weak_motor"},
      {"battery_sag", with([](auto& e) { e.battery_sag = {true, 0.25, 11.1, 0.7}; }),
       {{"battery_sag", {{"loss_per_ah", 0.25}}}}, true, "slow drift absorbed by the integrator"},
      {"battery_sag_commands_only", with([](auto& e) { e.battery_sag = {true, 0.25, 11.1, 0.7}; }),
       {{"battery_sag", {{"loss_per_ah", 0.25}}}}, false, "no speeds recorded: thrust loss like thrust_scale"},
      {"quadratic_drag", with([](auto& e) { e.quadratic_drag = {true, 0.04, 0.04, 0.08, 1.225}; }),
       {{"quadratic_drag", {{"cd_area_x_m2", 0.04}, {"cd_area_y_m2", 0.04}, {"cd_area_z_m2", 0.08}}}}, true,
       "drag like rotor_drag, told by its growth with speed (up to 5.5 m/s)", 2.0},
      {"wind_and_rotor_drag", with([](auto& e) {
         e.rotor_drag = {true, 0.4, 0.4, 0.2};
         e.wind = {true, 1.5, -1.0, 0.0, 0.15, 2.0, 3};
       }),
       {{"rotor_drag", {{"dx_per_s", 0.4}, {"dy_per_s", 0.4}, {"dz_per_s", 0.2}}},
        {"wind", {{"vx_mps", 1.5}, {"vy_mps", -1.0}}}}, true,
       "two at once, with gusts; the controller leans into the wind"},
      {"rotor_gyro", with([](auto& e) { e.rotor_gyro = {true, 6e-5}; }),
       {{"rotor_gyro", {{"rotor_inertia_kgm2", 6e-5}}}}, true,
       "yaw torque below the per-sample noise, only while the rotors accelerate"},
  };
}

// One line per case for tests/modelfit/suite_table.sh:
//   SUITE|case|concealment|named effects|param=true/fit ...|held-out improvement
void print_suite_row(const Case& c, const mf::Diagnosis& d) {
  std::string named, params;
  for (const auto& e : d.effects) named += (named.empty() ? "" : " ") + e.name;
  for (const auto& [effect, truth] : c.expected)
    for (const auto& [k, v] : truth) {
      char buf[128];
      const mf::NamedEffect* found = nullptr;
      for (const auto& e : d.effects)
        if (e.name == effect && e.params.count(k)) found = &e;
      if (found) std::snprintf(buf, sizeof buf, "%s=%.4g/%.4g ", k.c_str(), v, found->params.at(k));
      else std::snprintf(buf, sizeof buf, "%s=%.4g/- ", k.c_str(), v);
      params += buf;
    }
  std::printf("SUITE|%s|%s|%s|%s|%.3f\n", c.name.c_str(), c.concealment.c_str(), named.empty() ? "(none)" : named.c_str(),
              params.c_str(), d.improvement);
}

class OneEffect : public ::testing::TestWithParam<Case> {};

TEST_P(OneEffect, IsNamedWithItsParameters) {
  const Case& c = GetParam();
  fm::VehicleModel truth;
  truth.effects = c.effects;
  mf::test::SyntheticOptions so;
  so.duration_s = 36.0;
  so.record_speeds = c.speeds;
  so.speed_scale = c.speed_scale;
  if (!c.speeds) so.speed_noise = 0.0;
  const auto log = mf::test::synthetic_flight(truth, so);
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(log, fm::VehicleModel{}, {}, d), "");
  std::printf("%s: verdict %s, improvement %.3f\n", c.name.c_str(), d.missing_physics ? "missing" : "none", d.improvement);
  print_suite_row(c, d);
  for (const auto& e : d.effects)
    for (const auto& [k, v] : e.params) std::printf("  %s.%s = %.5g +- %.2g\n", e.name.c_str(), k.c_str(), v, e.stderr_.at(k));
  for (const auto& cand : d.candidates)
    std::printf("  cand r%d %-16s bic %10.1f cv %10.1f blocks %d win %.3f z %.1f %s %s\n", cand.round, cand.name.c_str(),
                cand.bic_gain, cand.cv_gain, cand.blocks_improved, cand.window_gain, cand.max_z,
                cand.accepted ? "ACCEPTED" : "", cand.note.c_str());
  for (const auto& m : d.mismatch)
    std::printf("  mismatch %s: %zu segments, %.0f %%, %s (AUC %.2f)\n", m.channel.c_str(), m.segments.size(),
                100 * m.fraction, m.regime.c_str(), m.regime_auc);
  EXPECT_TRUE(d.missing_physics);
  std::set<std::string> named, expected;
  for (const auto& e : d.effects) named.insert(e.name);
  for (const auto& [name, p] : c.expected) expected.insert(name);
  ASSERT_EQ(named, expected) << "named other effects than those in the truth plant";
  for (const auto& e : d.effects)
    for (const auto& [k, v] : c.expected.at(e.name)) {
      ASSERT_TRUE(e.params.count(k)) << e.name << "." << k;
      EXPECT_NEAR(e.params.at(k), v, 0.15 * std::abs(v)) << e.name << "." << k;
    }
  EXPECT_GE(d.improvement, 0.5);
  EXPECT_FALSE(d.mismatch.empty());
  // The evidence reports each candidate's own fitted parameters: within the catalogue's bounds.
  for (const auto& cand : d.candidates)
    for (const auto& spec : mf::catalogue(fm::VehicleModel{}))
      if (spec.name == cand.name)
        for (const auto& ps : spec.params)
          if (cand.params.count(ps.name)) {
            const double v = cand.params.at(ps.name);
            EXPECT_TRUE(v >= ps.lower - 1e-9 && v <= ps.upper + 1e-9)
                << "round " << cand.round << " " << cand.name << "." << ps.name << " = " << v;
          }
}

INSTANTIATE_TEST_SUITE_P(Synthetic, OneEffect, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& p) { return p.param.name; });

TEST(NoEffect, NoMissingPhysicsOverSeeds) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    mf::test::SyntheticOptions so;
    so.duration_s = 36.0;
    so.seed = seed;
    const auto log = mf::test::synthetic_flight(fm::VehicleModel{}, so);
    mf::Diagnosis d;
    ASSERT_EQ(mf::diagnose(log, fm::VehicleModel{}, {}, d), "");
    std::string named;
    for (const auto& e : d.effects) named += e.name + " ";
    for (const auto& cand : d.candidates)
      std::printf("  seed %llu cand r%d %-16s bic %10.1f cv %10.1f blocks %d win %.3f z %.1f %s\n",
                  static_cast<unsigned long long>(seed), cand.round, cand.name.c_str(), cand.bic_gain, cand.cv_gain,
                  cand.blocks_improved, cand.window_gain, cand.max_z, cand.note.c_str());
    std::printf("SUITE|none_seed_%llu|no effect in the truth plant|%s|-|-\n", static_cast<unsigned long long>(seed),
                named.empty() ? "(none)" : named.c_str());
    EXPECT_FALSE(d.missing_physics) << "seed " << seed << " named: " << named;
  }
}

}  // namespace
