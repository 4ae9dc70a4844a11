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
       {{"rotor_drag", {{"dx_per_s", 0.4}, {"dy_per_s", 0.3}, {"dz_per_s", 0.2}}}}},
      {"motor_lag", with([](auto& e) { e.motor_lag = {true, 0.05, 0.08}; }),
       {{"motor_lag", {{"tau_up_s", 0.05}, {"tau_down_s", 0.08}}}}},
      {"transport_delay", with([](auto& e) { e.transport_delay = {true, 0.03}; }), {{"transport_delay", {{"delay_s", 0.03}}}}},
      {"thrust_scale", with([](auto& e) { e.thrust_scale = {true, 0.9}; }), {{"thrust_scale", {{"scale", 0.9}}}}},
      {"mass_error", with([](auto& e) { e.mass_error = {true, 0.15}; }), {{"mass_error", {{"payload_kg", 0.15}}}}},
      {"ground_effect", with([](auto& e) { e.ground_effect = {true, 0.12}; }),
       {{"ground_effect", {{"rotor_radius_m", 0.12}}}}},
      // Without recorded rotor speeds lag and delay show only through the forces and torques, and
      // must still be told apart.
      {"motor_lag_commands_only", with([](auto& e) { e.motor_lag = {true, 0.06, 0.06}; }),
       {{"motor_lag", {{"tau_up_s", 0.06}, {"tau_down_s", 0.06}}}}, false},
      {"transport_delay_commands_only", with([](auto& e) { e.transport_delay = {true, 0.04}; }),
       {{"transport_delay", {{"delay_s", 0.04}}}}, false},
      // Two at once.
      {"rotor_drag_and_thrust_scale", with([](auto& e) {
         e.rotor_drag = {true, 0.4, 0.4, 0.2};
         e.thrust_scale = {true, 0.9};
       }),
       {{"rotor_drag", {{"dx_per_s", 0.4}, {"dy_per_s", 0.4}, {"dz_per_s", 0.2}}}, {"thrust_scale", {{"scale", 0.9}}}}},
  };
}

class OneEffect : public ::testing::TestWithParam<Case> {};

TEST_P(OneEffect, IsNamedWithItsParameters) {
  const Case& c = GetParam();
  fm::VehicleModel truth;
  truth.effects = c.effects;
  mf::test::SyntheticOptions so;
  so.duration_s = 36.0;
  so.record_speeds = c.speeds;
  if (!c.speeds) so.speed_noise = 0.0;
  const auto log = mf::test::synthetic_flight(truth, so);
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(log, fm::VehicleModel{}, {}, d), "");
  std::printf("%s: verdict %s, improvement %.3f\n", c.name.c_str(), d.missing_physics ? "missing" : "none", d.improvement);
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
      EXPECT_NEAR(e.params.at(k), v, 0.15 * v) << e.name << "." << k;
    }
  EXPECT_GE(d.improvement, 0.5);
  EXPECT_FALSE(d.mismatch.empty());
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
    EXPECT_FALSE(d.missing_physics) << "seed " << seed << " named: " << named;
  }
}

}  // namespace
