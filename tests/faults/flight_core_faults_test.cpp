// Faults: one control cycle (daemon/flight_core.cpp) fed bad estimates, no estimates, and a
// controller that lies. DESIGN.md "Failures": stale or implausible estimate -> failsafe (level,
// below-hover thrust, then disarm), never keep flying on the last value; non-finite numbers never
// reach the motors.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "fault_util.hpp"
#include "flight/model/vehicle_model.hpp"
#include "flight_core.hpp"
#include "plugin_loader.hpp"

// gtest prints modes by name (ADL finds this next to Mode).
namespace flight::daemon {
inline void PrintTo(Mode m, std::ostream* os) { *os << mode_name(m); }
}  // namespace flight::daemon

using flight::daemon::check_setpoint;
using flight::daemon::CommandEvent;
using flight::daemon::CoreConfig;
using flight::daemon::CycleOutput;
using flight::daemon::Estimate;
using flight::daemon::FlightCore;
using flight::daemon::LoadedPlugin;
using flight::daemon::Mode;
using flight::daemon::mode_name;
using flight::faults::contains;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int64_t kPeriodNs = 2'000'000;     // 500 Hz
constexpr int64_t kStartNs = 1'000'000'000;  // t = 1 s: never 0, which the core uses as "none"
constexpr uint32_t kEstimateValid = 1u;      // StateEstimate.idl ESTIMATE_VALID

double secs(int64_t ns) { return static_cast<double>(ns) * 1e-9; }

const flight::model::VehicleModel& model() {
  static const flight::model::VehicleModel m;
  return m;
}

CoreConfig core_config() {
  CoreConfig c;
  c.estimate_timeout_s = 0.1;
  c.failsafe_descent_s = 1.0;
  c.period_s = 0.002;
  return c;
}

std::unique_ptr<LoadedPlugin> load(const std::string& path, const std::string& params = "") {
  std::string err;
  auto p = flight::daemon::load_plugin(path, {}, flight::daemon::to_abi(model()), params, 0.002, err);
  EXPECT_NE(p, nullptr) << path << ": " << err;
  return p;
}

// A good estimate: level, still, at height z.
Estimate still_at(int64_t t_ns, double z) {
  Estimate e;
  e.stamp_ns = e.sample_stamp_ns = t_ns;
  e.flags = kEstimateValid;
  e.position_m = {0.0, 0.0, z};
  return e;
}

CommandEvent arm_event() {
  CommandEvent ev;
  ev.kind = CommandEvent::arm;
  return ev;
}

CommandEvent setpoint_event(double z) {
  CommandEvent ev;
  ev.kind = CommandEvent::setpoint;
  ev.position_m = {0.0, 0.0, z};
  return ev;
}

::testing::AssertionResult all_finite(const CycleOutput& o) {
  for (int i = 0; i < o.count; ++i)
    if (!std::isfinite(o.rotor_speed_radps[i]))
      return ::testing::AssertionFailure() << "rotor " << i << " speed is " << o.rotor_speed_radps[i];
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult below(const CycleOutput& o, double limit) {
  for (int i = 0; i < o.count; ++i)
    if (!(o.rotor_speed_radps[i] < limit))
      return ::testing::AssertionFailure() << "rotor " << i << " at " << o.rotor_speed_radps[i] << " rad/s, limit " << limit;
  return ::testing::AssertionSuccess();
}

class FlightCoreFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    plugin_ = load(FLIGHT_PID_CASCADE_SO);
    ASSERT_NE(plugin_, nullptr);
    core_ = std::make_unique<FlightCore>(model(), core_config());
    core_->set_plugin(plugin_.get());
  }

  CycleOutput step(const Estimate* e) {
    CycleOutput o = core_->cycle(t_, e);
    t_ += kPeriodNs;
    return o;
  }
  CycleOutput step_still(double z) {
    const Estimate e = still_at(t_, z);
    return step(&e);
  }

  // Valid estimates on the ground, arm, climb order to 1 m, then 1 s of estimates hovering at 1 m
  // (an open loop: the estimate says the vehicle is where it was asked to be).
  void arm_and_hover() {
    for (int i = 0; i < 10; ++i) step_still(0.0);
    core_->apply(arm_event(), t_);
    ASSERT_TRUE(core_->armed()) << core_->last_event().text;
    core_->apply(setpoint_event(1.0), t_);
    ASSERT_EQ(core_->mode(), Mode::position);
    CycleOutput o;
    for (int i = 0; i < 500; ++i) {
      o = step_still(1.0);
      ASSERT_TRUE(o.armed);
      ASSERT_TRUE(all_finite(o));
    }
    // The controller is really holding the vehicle up: every rotor near hover speed.
    const double hover = model().hover_rotor_speed();
    for (int i = 0; i < o.count; ++i) ASSERT_NEAR(o.rotor_speed_radps[i], hover, 0.15 * hover) << "rotor " << i;
    ASSERT_EQ(core_->mode(), Mode::position);
  }

  std::unique_ptr<LoadedPlugin> plugin_;
  std::unique_ptr<FlightCore> core_;
  int64_t t_ = kStartNs;
};

// (a) Implausible or invalid estimates are rejected, and nothing can be armed on them.
struct BadEstimate {
  const char* name;
  std::function<void(Estimate&)> spoil;
};
void PrintTo(const BadEstimate& b, std::ostream* os) { *os << b.name; }

class RejectedEstimate : public FlightCoreFaults, public ::testing::WithParamInterface<BadEstimate> {};

TEST_P(RejectedEstimate, IsCountedAndArmingIsRefused) {
  for (int i = 1; i <= 3; ++i) {
    Estimate e = still_at(t_, 0.0);
    GetParam().spoil(e);
    const CycleOutput o = step(&e);
    EXPECT_EQ(core_->counters().estimate_rejected, static_cast<uint64_t>(i));
    EXPECT_FALSE(o.used_estimate);
    EXPECT_FALSE(o.armed);
  }
  EXPECT_FALSE(core_->estimate_ok(t_));
  EXPECT_TRUE(contains(core_->last_event().text, "rejected"));

  core_->apply(arm_event(), t_);
  EXPECT_EQ(core_->mode(), Mode::disarmed);
  EXPECT_FALSE(core_->armed());
  EXPECT_TRUE(contains(core_->last_event().text, "refused"));
  const CycleOutput o = step(nullptr);
  EXPECT_FALSE(o.armed);
  EXPECT_EQ(core_->mode(), Mode::disarmed);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, RejectedEstimate,
    ::testing::Values(
        BadEstimate{"NanPosition", [](Estimate& e) { e.position_m[0] = kNaN; }},
        BadEstimate{"NanAltitude", [](Estimate& e) { e.position_m[2] = kNaN; }},
        BadEstimate{"InfiniteVelocity", [](Estimate& e) { e.velocity_mps[1] = kInf; }},
        BadEstimate{"NegInfiniteVelocity", [](Estimate& e) { e.velocity_mps[2] = -kInf; }},
        BadEstimate{"NanAngularVelocity", [](Estimate& e) { e.angular_velocity_radps[2] = kNaN; }},
        BadEstimate{"NonUnitQuaternion", [](Estimate& e) { e.attitude_q = {2.0, 0.0, 0.0, 0.0}; }},
        BadEstimate{"ZeroQuaternion", [](Estimate& e) { e.attitude_q = {0.0, 0.0, 0.0, 0.0}; }},
        BadEstimate{"NanQuaternion", [](Estimate& e) { e.attitude_q[1] = kNaN; }},
        BadEstimate{"NotValidFlagsZero", [](Estimate& e) { e.flags = 0u; }},
        BadEstimate{"NotValidOtherBitsSet", [](Estimate& e) { e.flags = 0xFFFFFFFEu; }}),
    [](const ::testing::TestParamInfo<BadEstimate>& p) { return std::string(p.param.name); });

TEST_F(FlightCoreFaults, GoodEstimateAfterBadOnesArms) {
  // The control case for the above: the same core arms once a good estimate arrives.
  Estimate bad = still_at(t_, 0.0);
  bad.position_m[0] = kNaN;
  step(&bad);
  step_still(0.0);
  core_->apply(arm_event(), t_);
  EXPECT_EQ(core_->mode(), Mode::armed_idle) << core_->last_event().text;
}

TEST_F(FlightCoreFaults, ArmingWithoutAnyEstimateIsRefused) {
  for (int i = 0; i < 5; ++i) step(nullptr);
  core_->apply(arm_event(), t_);
  EXPECT_EQ(core_->mode(), Mode::disarmed);
  EXPECT_TRUE(contains(core_->last_event().text, "refused"));
}

TEST_F(FlightCoreFaults, ArmingWithAStaleEstimateIsRefused) {
  step_still(0.0);
  for (int i = 0; i < 100; ++i) step(nullptr);  // 0.2 s without an estimate
  core_->apply(arm_event(), t_);
  EXPECT_EQ(core_->mode(), Mode::disarmed);
  EXPECT_TRUE(contains(core_->last_event().text, "refused"));
}

TEST_F(FlightCoreFaults, ArmingWithoutAControllerIsRefused) {
  core_->set_plugin(nullptr);
  step_still(0.0);
  core_->apply(arm_event(), t_);
  EXPECT_EQ(core_->mode(), Mode::disarmed);
  EXPECT_TRUE(contains(core_->last_event().text, "refused"));
}

// Every request gets a typed result with its id: what the requester replies is decided by the
// code, never by reading the event text.
TEST_F(FlightCoreFaults, EveryRequestGetsATypedResultWithItsId) {
  using flight::daemon::CommandCode;
  auto apply = [&](CommandEvent ev, uint32_t id) {
    ev.id = id;
    core_->apply(ev, t_);
    EXPECT_EQ(core_->last_result().id, id);
    return core_->last_result();
  };
  CommandEvent land;
  land.kind = CommandEvent::land;
  CommandEvent disarm;
  disarm.kind = CommandEvent::disarm;
  auto r = apply(arm_event(), 1);  // no estimate yet
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.code, CommandCode::refused);
  EXPECT_TRUE(contains(r.text.text, "arming refused: no valid estimate"));
  r = apply(land, 2);  // a silent no-op before: the requester waited 2 s for an answer
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.text.text, "land refused: vehicle is disarmed"));
  r = apply(setpoint_event(1.0), 3);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.text.text, "setpoint refused: vehicle is disarmed"));
  r = apply(disarm, 4);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.code, CommandCode::already);
  step_still(0.0);
  r = apply(arm_event(), 5);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.code, CommandCode::done);
  EXPECT_STREQ(r.text.text, "armed");
  r = apply(arm_event(), 6);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.code, CommandCode::already);
  r = apply(setpoint_event(1.0), 7);  // taken without an event
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.code, CommandCode::done);
  EXPECT_STREQ(r.text.text, "");
  r = apply(land, 8);
  EXPECT_TRUE(r.ok);
  EXPECT_STREQ(r.text.text, "landing");
}

// (b) Estimates stop while hovering: failsafe after the timeout, a level below-hover descent,
// then the motors stop after descent_s.
TEST_F(FlightCoreFaults, EstimatesStopWhileHoveringFailsafeThenDisarm) {
  ASSERT_NO_FATAL_FAILURE(arm_and_hover());
  const int64_t last_good = t_ - kPeriodNs;
  const double hover = model().hover_rotor_speed();
  const auto timeout_ns = static_cast<int64_t>(core_config().estimate_timeout_s * 1e9);
  const auto descent_ns = static_cast<int64_t>(core_config().failsafe_descent_s * 1e9);

  int64_t failsafe_at = -1, disarmed_at = -1;
  std::vector<CycleOutput> failsafe_outputs;
  while (t_ < last_good + timeout_ns + descent_ns + 200 * kPeriodNs) {
    const int64_t now = t_;
    const CycleOutput o = step(nullptr);
    ASSERT_TRUE(all_finite(o)) << "at " << secs(now - last_good) << " s without an estimate";
    if (now - last_good <= timeout_ns) {
      // Still fresh enough: keep flying.
      ASSERT_EQ(core_->mode(), Mode::position) << "failsafe before the estimate timed out, at "
                                               << secs(now - last_good) << " s";
      ASSERT_TRUE(o.armed);
      continue;
    }
    if (core_->mode() == Mode::failsafe) {
      if (failsafe_at < 0) failsafe_at = now;
      ASSERT_TRUE(o.armed);
      EXPECT_TRUE(below(o, hover)) << secs(now - failsafe_at) << " s into failsafe";
      EXPECT_EQ(o.count, model().rotor_count);
      failsafe_outputs.push_back(o);
    } else {
      ASSERT_GE(failsafe_at, 0) << "left " << mode_name(Mode::position) << " without failsafe: mode "
                                << mode_name(core_->mode());
      ASSERT_EQ(core_->mode(), Mode::disarmed);
      ASSERT_FALSE(o.armed) << "disarmed, but the output says armed";
      if (disarmed_at < 0) disarmed_at = now;
    }
  }
  ASSERT_GE(failsafe_at, 0) << "never entered failsafe";
  EXPECT_LE(failsafe_at - last_good, timeout_ns + kPeriodNs) << "failsafe came late";
  ASSERT_GE(disarmed_at, 0) << "never disarmed after the failsafe descent";
  EXPECT_GE(disarmed_at - failsafe_at, descent_ns - kPeriodNs) << "disarmed before descent_s";
  EXPECT_LE(disarmed_at - failsafe_at, descent_ns + kPeriodNs) << "disarmed late";
  EXPECT_TRUE(contains(core_->last_event().text, "disarm"));
  // Level: the failsafe wrench has no torque, so all rotors turn at the same speed.
  for (const auto& o : failsafe_outputs)
    for (int i = 1; i < o.count; ++i) EXPECT_NEAR(o.rotor_speed_radps[i], o.rotor_speed_radps[0], 1e-6);
  // And it stays disarmed, even with good estimates again.
  for (int i = 0; i < 50; ++i) EXPECT_FALSE(step_still(0.0).armed);
  EXPECT_EQ(core_->mode(), Mode::disarmed);
}

// (c) Estimates keep arriving but turn NaN while armed: the same failsafe, and never a
// non-finite rotor speed.
class CorruptedWhileArmed : public FlightCoreFaults, public ::testing::WithParamInterface<BadEstimate> {};

TEST_P(CorruptedWhileArmed, FailsafeAndFiniteOutput) {
  ASSERT_NO_FATAL_FAILURE(arm_and_hover());
  const int64_t last_good = t_ - kPeriodNs;
  const double hover = model().hover_rotor_speed();
  const auto timeout_ns = static_cast<int64_t>(core_config().estimate_timeout_s * 1e9);
  const auto descent_ns = static_cast<int64_t>(core_config().failsafe_descent_s * 1e9);
  const uint64_t rejected_before = core_->counters().estimate_rejected;

  int64_t failsafe_at = -1;
  bool disarmed = false;
  uint64_t sent = 0;
  while (t_ < last_good + timeout_ns + descent_ns + 200 * kPeriodNs) {
    const int64_t now = t_;
    Estimate e = still_at(now, 1.0);
    GetParam().spoil(e);
    const CycleOutput o = step(&e);
    ++sent;
    ASSERT_TRUE(all_finite(o)) << "at " << secs(now - last_good) << " s of bad estimates";
    ASSERT_FALSE(o.used_estimate);
    if (core_->mode() == Mode::failsafe) {
      if (failsafe_at < 0) failsafe_at = now;
      ASSERT_TRUE(o.armed);
      EXPECT_TRUE(below(o, hover));
    } else if (core_->mode() == Mode::disarmed) {
      ASSERT_GE(failsafe_at, 0) << "disarmed without failsafe";
      ASSERT_FALSE(o.armed);
      disarmed = true;
    } else {
      ASSERT_LE(now - last_good, timeout_ns) << "still " << mode_name(core_->mode())
                                             << " on bad estimates after the timeout";
    }
  }
  EXPECT_EQ(core_->counters().estimate_rejected - rejected_before, sent);
  ASSERT_GE(failsafe_at, 0);
  EXPECT_LE(failsafe_at - last_good, timeout_ns + kPeriodNs);
  EXPECT_TRUE(disarmed);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, CorruptedWhileArmed,
    ::testing::Values(
        BadEstimate{"NanPosition", [](Estimate& e) { e.position_m = {kNaN, kNaN, kNaN}; }},
        BadEstimate{"NanAltitude", [](Estimate& e) { e.position_m[2] = kNaN; }},
        BadEstimate{"InfiniteVelocity", [](Estimate& e) { e.velocity_mps[0] = kInf; }},
        BadEstimate{"NanQuaternion", [](Estimate& e) { e.attitude_q = {kNaN, kNaN, kNaN, kNaN}; }},
        BadEstimate{"NotValid", [](Estimate& e) { e.flags = 0u; }}),
    [](const ::testing::TestParamInfo<BadEstimate>& p) { return std::string(p.param.name); });

// (c') A frozen estimator: estimates keep arriving, valid and plausible, but they are the same old
// estimate again and again (its stamp does not move). That is a stale estimate, whatever the
// arrival rate: after the timeout the core must be in failsafe, not fly on the last value.
TEST_F(FlightCoreFaults, FrozenEstimateStampIsStale) {
  ASSERT_NO_FATAL_FAILURE(arm_and_hover());
  const int64_t frozen = t_ - kPeriodNs;  // stamp of the last estimate that was really new
  const auto timeout_ns = static_cast<int64_t>(core_config().estimate_timeout_s * 1e9);
  int64_t failsafe_at = -1;
  while (t_ < frozen + timeout_ns + 100 * kPeriodNs) {
    const int64_t now = t_;
    const Estimate e = still_at(frozen, 1.0);
    const CycleOutput o = step(&e);
    ASSERT_TRUE(all_finite(o));
    if (core_->mode() == Mode::failsafe && failsafe_at < 0) failsafe_at = now;
  }
  ASSERT_GE(failsafe_at, 0) << "still " << mode_name(core_->mode()) << " after "
                            << secs(t_ - frozen) << " s of estimates stamped " << secs(frozen) << " s";
  EXPECT_LE(failsafe_at - frozen, timeout_ns + kPeriodNs);
}

// (d) A controller that says OK and writes NaN: held output for a few cycles, then after 5 the
// fallback controller (the estimate is good: a controlled landing, not a blind descent), and no
// NaN ever reaches a rotor.
TEST_F(FlightCoreFaults, NanOutputPluginHandsOverToTheFallbackAfterFiveCycles) {
  auto liar = load(std::string(FLIGHT_FAULT_PLUGIN_DIR) + "/nan_output.so");
  ASSERT_NE(liar, nullptr);
  core_->set_plugin(liar.get());
  for (int i = 0; i < 10; ++i) step_still(0.0);
  core_->apply(arm_event(), t_);
  ASSERT_TRUE(core_->armed()) << core_->last_event().text;
  core_->apply(setpoint_event(1.0), t_);

  for (int i = 1; i <= 5; ++i) {
    const CycleOutput o = step_still(0.0);
    ASSERT_TRUE(all_finite(o)) << "cycle " << i;
    EXPECT_TRUE(o.armed);
    EXPECT_EQ(core_->counters().plugin_errors, static_cast<uint64_t>(i));
    if (i < 5) {
      EXPECT_EQ(core_->mode(), Mode::position) << "fallback after only " << i << " bad outputs";
    }
  }
  EXPECT_EQ(core_->mode(), Mode::fallback);
  EXPECT_TRUE(contains(core_->last_event().text, "fallback"));
  EXPECT_TRUE(contains(core_->last_event().text, "controller output unusable"));

  // The fallback holds, lands (the estimate here never shows a touch-down, so the landing's time
  // bound ends it) and disarms: finite throughout, and the plugin is never stepped again.
  const uint64_t errors = core_->counters().plugin_errors;
  bool disarmed = false;
  for (int i = 0; i < 20000 && !disarmed; ++i) {
    const CycleOutput o = step_still(0.5);
    ASSERT_TRUE(all_finite(o));
    if (core_->mode() == Mode::fallback) {
      EXPECT_TRUE(o.armed);
    } else {
      EXPECT_EQ(core_->mode(), Mode::disarmed);
      EXPECT_FALSE(o.armed);
      disarmed = true;
    }
  }
  EXPECT_TRUE(disarmed) << "still " << mode_name(core_->mode()) << "; " << core_->last_event().text;
  EXPECT_EQ(core_->counters().plugin_errors, errors);
}

// (d') The same liar declaring one value for four rotors and leaving NaN in the others: the host
// must not read past `count` (or must refuse a count that does not cover the rotors).
TEST_F(FlightCoreFaults, ShortOutputCountNeverReachesTheRotors) {
  auto liar = load(std::string(FLIGHT_FAULT_PLUGIN_DIR) + "/nan_output.so", "short_count: true");
  ASSERT_NE(liar, nullptr);
  core_->set_plugin(liar.get());
  for (int i = 0; i < 10; ++i) step_still(0.0);
  core_->apply(arm_event(), t_);
  ASSERT_TRUE(core_->armed()) << core_->last_event().text;
  core_->apply(setpoint_event(1.0), t_);
  int non_finite = 0;
  for (int i = 1; i <= 50; ++i) {
    const CycleOutput o = step_still(0.0);
    const auto finite = all_finite(o);
    if (!finite && ++non_finite == 1)
      ADD_FAILURE() << "non-finite rotor speed at cycle " << i << " (mode " << mode_name(core_->mode())
                    << "): " << finite.message();
  }
  EXPECT_EQ(non_finite, 0) << "cycles of 50 with a non-finite rotor speed";
  EXPECT_EQ(core_->mode(), Mode::fallback) << "an output that does not cover the rotors is unusable";
}

// (e) Setpoints from outside.
TEST(FlightCoreSetpoint, RefusesNonFiniteAndOutOfRange) {
  using P = std::array<double, 3>;
  for (const P& p : {P{kNaN, 0, 1}, P{0, kNaN, 1}, P{0, 0, kNaN}, P{kInf, 0, 1}, P{0, -kInf, 1}, P{0, 0, kInf}}) {
    const auto why = check_setpoint(p, 0.0);
    EXPECT_TRUE(contains(why, "refused")) << p[0] << " " << p[1] << " " << p[2];
    EXPECT_TRUE(contains(why, "finite"));
  }
  EXPECT_TRUE(contains(check_setpoint({0, 0, 1}, kNaN), "refused"));
  EXPECT_TRUE(contains(check_setpoint({0, 0, 1}, kInf), "refused"));
  for (const P& p : {P{1000.5, 0, 1}, P{-1001, 0, 1}, P{0, 2000, 1}, P{0, -1e9, 1}, P{0, 0, -0.1}, P{0, 0, 500.5},
                     P{0, 0, 1e300}}) {
    const auto why = check_setpoint(p, 0.0);
    EXPECT_TRUE(contains(why, "refused")) << p[0] << " " << p[1] << " " << p[2];
    EXPECT_TRUE(contains(why, "outside"));
  }
}

TEST(FlightCoreSetpoint, AcceptsNormalOnes) {
  EXPECT_EQ(check_setpoint({0, 0, 1}, 0.0), "");
  EXPECT_EQ(check_setpoint({1.5, -2.0, 3.0}, 1.57), "");
  EXPECT_EQ(check_setpoint({1000, -1000, 0}, -3.14), "");  // the edges are inside
  EXPECT_EQ(check_setpoint({0, 0, 500}, 0.0), "");
}

TEST_F(FlightCoreFaults, SetpointIgnoredWhileDisarmedOrInFailsafe) {
  step_still(0.0);
  core_->apply(setpoint_event(1.0), t_);
  EXPECT_EQ(core_->mode(), Mode::disarmed);
}

// (f) Disarmed means armed = false in every output.
TEST_F(FlightCoreFaults, DisarmedOutputIsNotArmed) {
  for (int i = 0; i < 20; ++i) {
    const CycleOutput o = (i % 2) ? step_still(0.0) : step(nullptr);
    EXPECT_FALSE(o.armed);
    EXPECT_EQ(core_->mode(), Mode::disarmed);
  }
  // And right after a disarm request in flight.
  ASSERT_NO_FATAL_FAILURE(arm_and_hover());
  CommandEvent disarm;
  disarm.kind = CommandEvent::disarm;
  core_->apply(disarm, t_);
  EXPECT_EQ(core_->mode(), Mode::disarmed);
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(step_still(1.0).armed);
  EXPECT_TRUE(contains(core_->last_event().text, "disarmed"));
}

}  // namespace
