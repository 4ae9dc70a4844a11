// flight-fit on several recordings at once: the flights are joined without integrating across
// them, the effects are fitted on all, and the cross-validation holds out one flight at a time, so
// a finding is tested on flights it was not fitted on.
#include <cmath>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "diagnose.hpp"
#include "replay.hpp"
#include "synthetic_flight.hpp"

namespace fm = flight::model;
namespace mf = flight::modelfit;

namespace {

std::vector<mf::FlightLog> flights(const fm::VehicleModel& truth, int count, double duration_s = 24.0) {
  std::vector<mf::FlightLog> out;
  for (int i = 0; i < count; ++i) {
    mf::test::SyntheticOptions so;
    so.duration_s = duration_s;
    so.seed = 11 + static_cast<uint64_t>(i);
    out.push_back(mf::test::synthetic_flight(truth, so));
  }
  return out;
}

std::set<std::string> named(const mf::Diagnosis& d) {
  std::set<std::string> s;
  for (const auto& e : d.effects) s.insert(e.name);
  return s;
}

}  // namespace

TEST(SeveralFlights, JoinedFlightsKeepTheirOwnTimeAndMotorState) {
  fm::VehicleModel truth;
  auto f = flights(truth, 2, 16.0);
  // The first recording ends in the air, its rotors near hover speed; the second starts at rest.
  f[0] = f[0].slice(0, f[0].size() / 2);
  ASSERT_TRUE(f[0].airborne.back());
  const auto log = mf::join(f, 1.0);
  ASSERT_EQ(log.check(), "");
  ASSERT_EQ(log.flights(), 2u);
  ASSERT_EQ(log.flight_starts, (std::vector<size_t>{0, f[0].size()}));
  EXPECT_NEAR(log.t[f[0].size()] - log.t[f[0].size() - 1], 1.0, 1e-9);
  EXPECT_EQ(log.flight_of(f[0].size() - 1), 0u);
  EXPECT_EQ(log.flight_of(f[0].size()), 1u);
  EXPECT_TRUE(log.starts_flight(f[0].size()));
  EXPECT_FALSE(log.starts_flight(0));
  // The motor model of the joined log is the two flights' own, sample for sample: its lag and
  // delay start again with the second flight instead of running on from the first (which would
  // carry the first flight's hover speed into the second's start).
  fm::ModelEffects e;
  e.motor_lag = {true, 0.05, 0.08};
  e.transport_delay = {true, 0.03};
  std::vector<mf::Rotors> joined, a, b;
  mf::simulate_rotors(log, truth, e, joined);
  mf::simulate_rotors(f[0], truth, e, a);
  mf::simulate_rotors(f[1], truth, e, b);
  ASSERT_EQ(joined.size(), a.size() + b.size());
  for (size_t k = 0; k < b.size(); ++k)
    for (int i = 0; i < truth.rotor_count; ++i)
      ASSERT_NEAR(joined[a.size() + k][static_cast<size_t>(i)], b[k][static_cast<size_t>(i)], 1e-9 * (1.0 + std::abs(b[k][static_cast<size_t>(i)])))
          << "sample " << k;  // the shifted time axis rounds the intervals' last bits differently
  // The interval that spans the gap is not used, and the gap does not enter the sampling period.
  mf::Replay r;
  ASSERT_EQ(mf::make_replay(log, truth, r), "");
  EXPECT_FALSE(r.valid[f[0].size() - 1]);
  EXPECT_NEAR(r.mean_dt, 1.0 / 500.0, 1e-6);
  // A slice keeps the start that falls inside it.
  const auto s = log.slice(10, log.size() - 10);
  EXPECT_EQ(s.flight_starts, (std::vector<size_t>{0, f[0].size() - 10}));
}

TEST(SeveralFlights, AnEffectIsFittedOnAllAndEachFlightIsPredictedByTheOthers) {
  fm::VehicleModel truth;
  truth.effects.rotor_drag = {true, 0.4, 0.3, 0.2};
  const auto log = mf::join(flights(truth, 3));
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(log, fm::VehicleModel{}, {}, d), "");
  EXPECT_EQ(d.folds, 3);
  EXPECT_TRUE(d.folds_are_flights);
  ASSERT_TRUE(d.missing_physics);
  ASSERT_EQ(named(d), (std::set<std::string>{"rotor_drag"}));
  const auto& p = d.effects[0].params;
  EXPECT_NEAR(p.at("dx_per_s"), 0.4, 0.06);
  EXPECT_NEAR(p.at("dy_per_s"), 0.3, 0.045);
  EXPECT_NEAR(p.at("dz_per_s"), 0.2, 0.03);
  ASSERT_EQ(d.improvement_by_flight.size(), 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_GE(d.improvement_by_flight[i], 0.5) << "flight " << i;
  // Every accepted candidate improved every held-out flight.
  for (const auto& c : d.candidates)
    if (c.accepted) EXPECT_EQ(c.blocks_improved, 3) << c.name;
}

TEST(SeveralFlights, FlightsWithoutAnEffectHaveNoMissingPhysics) {
  const auto log = mf::join(flights(fm::VehicleModel{}, 3));
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(log, fm::VehicleModel{}, {}, d), "");
  EXPECT_TRUE(d.folds_are_flights);
  EXPECT_FALSE(d.missing_physics) << "named: " << [&] {
    std::string s;
    for (const auto& n : named(d)) s += n + " ";
    return s;
  }();
}

TEST(SeveralFlights, AnEffectOfOneFlightOnlyIsNotTheVehicles) {
  // A payload carried on one flight of three: it is not a property of the vehicle. Fitted on the
  // others, it predicts the flights without it worse, and it is not named.
  fm::VehicleModel loaded;
  loaded.effects.mass_error = {true, 0.15};
  auto f = flights(fm::VehicleModel{}, 2);
  f.push_back(flights(loaded, 3).back());
  const auto log = mf::join(f);
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(log, fm::VehicleModel{}, {}, d), "");
  EXPECT_EQ(named(d).count("mass_error"), 0u);
  bool tried = false;
  for (const auto& c : d.candidates)
    if (c.name == "mass_error" && c.round == 1) {
      tried = true;
      EXPECT_GE(c.blocks_worse, 2) << c.note;
    }
  EXPECT_TRUE(tried);
}
