// Per-input failsafes of one control cycle (daemon/flight_core.cpp), driven cycle by cycle with
// synthetic inputs: the estimate says the vehicle is where its reference is (an open loop), and
// each test takes one input away. DESIGN.md "Failures": every input has a freshness limit.
//   mocap lost (estimate still valid, on the IMU) -> hold position for mocap_hold_s -> land -> disarm
//   mocap back during the hold -> the mode and position hold from before
//   ground setpoint link lost -> hover where it is -> land after setpoint_land_after_s
//   link back while hovering -> follow the stream again
//   setpoint_loss: hold_last -> the last reference extrapolated with its velocity (seed 004's fly-away)
//   non-finite or out-of-volume ground setpoints -> rejected, counted, never flown
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <ostream>
#include <string>
#include <unistd.h>

#include "config.hpp"
#include "flight/mission/mission.hpp"
#include "flight/model/vehicle_model.hpp"
#include "flight_core.hpp"
#include "plugin_loader.hpp"

namespace flight::daemon {
inline void PrintTo(Mode m, std::ostream* os) { *os << mode_name(m); }
}  // namespace flight::daemon

using namespace flight::daemon;

namespace {

constexpr int64_t kPeriodNs = 2'000'000;     // 500 Hz
constexpr int64_t kStartNs = 1'000'000'000;  // never 0, which the core reads as "none"
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double secs(int64_t ns) { return static_cast<double>(ns) * 1e-9; }
int64_t ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

const flight::model::VehicleModel& model() {
  static const flight::model::VehicleModel m;
  return m;
}

::testing::AssertionResult has(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << part << "\" not in \"" << text << "\"";
}

class InputFailsafe : public ::testing::Test {
 protected:
  void SetUp() override { make_core(config()); }

  static CoreConfig config() {
    CoreConfig c;
    c.estimate_timeout_s = 0.1;
    c.failsafe_descent_s = 1.0;
    c.mocap_timeout_s = 0.2;
    c.mocap_hold_s = 1.0;
    c.setpoint_timeout_s = 0.25;
    c.setpoint_land_after_s = 1.0;
    return c;
  }
  void make_core(const CoreConfig& c) {
    std::string err;
    plugin_ = load_plugin(FLIGHT_PID_CASCADE_SO, {}, to_abi(model()), "", 0.002, err);
    ASSERT_NE(plugin_, nullptr) << err;
    core_ = std::make_unique<FlightCore>(model(), c);
    core_->set_plugin(plugin_.get());
  }

  // One cycle. The estimate is at `at` (default: the previous cycle's reference, so the vehicle
  // "tracks perfectly"), its mocap sample fresh unless mocap is off; the ground setpoint only
  // while the ground stream is on.
  CycleOutput step() {
    Estimate e;
    e.stamp_ns = e.sample_stamp_ns = t_;
    e.flags = 1;
    e.position_m = pos_;
    if (mocap_on_) last_mocap_ns_ = t_;
    e.mocap_sample_stamp_ns = last_mocap_ns_;
    GroundSetpoint g;
    const GroundSetpoint* gp = nullptr;
    if (ground_on_) {
      g.stamp_ns = t_;
      g.seq = seq_++;
      const double s = secs(t_ - kStartNs);
      g.position_m = {ground_v_ * s, 0.0, 1.0};
      g.velocity_mps = {ground_v_, 0.0, 0.0};
      gp = &g;
    }
    const CycleOutput o = core_->cycle(t_, &e, gp);
    if (track_) pos_ = {o.reference.position_m[0], o.reference.position_m[1], std::max(0.0, o.reference.position_m[2])};
    t_ += kPeriodNs;
    return o;
  }
  CycleOutput run_for(double s) {
    CycleOutput o;
    for (int64_t end = t_ + ns(s); t_ < end;) o = step();
    return o;
  }
  // On the ground, armed, then asked to 1 m and hovering there.
  void arm_and_hover() {
    pos_ = {0, 0, 0};
    run_for(0.05);
    CommandEvent arm;
    arm.kind = CommandEvent::arm;
    core_->apply(arm, t_);
    ASSERT_TRUE(core_->armed()) << core_->last_event().text;
    CommandEvent sp;
    sp.kind = CommandEvent::setpoint;
    sp.position_m = {0, 0, 1};
    core_->apply(sp, t_);
    run_for(0.5);
    ASSERT_EQ(core_->mode(), Mode::position);
  }
  void start_following() {
    ground_on_ = true;
    run_for(0.1);
    CommandEvent f;
    f.kind = CommandEvent::follow;
    core_->apply(f, t_);
    ASSERT_EQ(core_->mode(), Mode::follow) << core_->last_event().text;
  }
  // Cycles until the mode changes (at most max_s); returns the time it took.
  double until_mode_leaves(Mode m, double max_s) {
    const int64_t t0 = t_;
    while (core_->mode() == m && t_ - t0 < ns(max_s)) step();
    return secs(t_ - t0);
  }

  std::unique_ptr<LoadedPlugin> plugin_;
  std::unique_ptr<FlightCore> core_;
  int64_t t_ = kStartNs;
  std::array<double, 3> pos_{};
  bool track_ = true, mocap_on_ = true, ground_on_ = false;
  int64_t last_mocap_ns_ = 0;
  double ground_v_ = 1.0;
  uint32_t seq_ = 0;
};

TEST_F(InputFailsafe, MocapLostHoldsThenLandsThenDisarms) {
  arm_and_hover();
  mocap_on_ = false;
  const int64_t lost = t_;
  // Within the mocap timeout nothing changes.
  run_for(0.15);
  EXPECT_EQ(core_->mode(), Mode::position);
  run_for(0.1);
  ASSERT_EQ(core_->mode(), Mode::mocap_hold);
  EXPECT_TRUE(has(core_->last_event().text, "mocap lost"));
  // The hold: the position where the loss was noticed, at rest, the controller flying it.
  CycleOutput o = step();
  EXPECT_TRUE(o.armed);
  EXPECT_TRUE(core_->stepped());
  EXPECT_NEAR(o.reference.position_m[2], 1.0, 1e-9);
  EXPECT_EQ(o.reference.velocity_mps[2], 0.0);
  EXPECT_FALSE(o.reference.landing);
  // Bounded: mocap_hold_s after the loss was noticed, a controlled landing.
  const double held = until_mode_leaves(Mode::mocap_hold, 3.0);
  EXPECT_NEAR(held, 1.0 - 0.25 + 0.2, 0.05);  // noticed 0.2 s after the loss, 0.25 s already run
  ASSERT_EQ(core_->mode(), Mode::failsafe_land);
  EXPECT_TRUE(has(core_->last_event().text, "landing"));
  o = run_for(0.5);
  EXPECT_TRUE(o.armed);
  EXPECT_TRUE(core_->stepped()) << "a controlled landing: the controller still steps";
  EXPECT_TRUE(o.reference.landing);
  EXPECT_LT(o.reference.position_m[2], 1.0 - 0.15);
  EXPECT_LT(o.reference.velocity_mps[2], 0.0);
  // Down at 0.4 m/s from 1 m, then 0.5 s on the ground: disarmed, never the blind descent.
  for (int i = 0; i < 5000 && core_->armed(); ++i) {
    step();
    ASSERT_NE(core_->mode(), Mode::failsafe);
  }
  EXPECT_FALSE(core_->armed());
  EXPECT_TRUE(has(core_->last_event().text, "landed after failsafe"));
  EXPECT_LT(secs(t_ - lost), 1.2 + 1.0 / 0.4 + 1.5);
}

TEST_F(InputFailsafe, AFailsafeLandingTheEstimateNeverSeesTouchDownIsBoundedInTime) {
  // On the IMU alone the estimate's height drifts: here it stays at 1 m whatever happens.
  arm_and_hover();
  mocap_on_ = false;
  run_for(0.3);
  ASSERT_EQ(core_->mode(), Mode::mocap_hold);
  track_ = false;
  until_mode_leaves(Mode::mocap_hold, 3.0);
  ASSERT_EQ(core_->mode(), Mode::failsafe_land);
  // The reference reaches the ground in 1 m / 0.4 m/s, then descent_s (1 s here) more.
  const double landing = until_mode_leaves(Mode::failsafe_land, 10.0);
  EXPECT_NEAR(landing, 1.0 / 0.4 + 1.0, 0.01);
  EXPECT_FALSE(core_->armed());
  EXPECT_TRUE(has(core_->last_event().text, "failsafe landing time elapsed"));
}

TEST_F(InputFailsafe, MocapBackDuringTheHoldResumesThePreviousHold) {
  arm_and_hover();
  CommandEvent sp;
  sp.kind = CommandEvent::setpoint;
  sp.position_m = {0.5, 0, 1};
  core_->apply(sp, t_);
  track_ = false;  // the vehicle has not got there yet: the hold is where it is, not where it goes
  mocap_on_ = false;
  run_for(0.3);
  ASSERT_EQ(core_->mode(), Mode::mocap_hold);
  CycleOutput o = step();
  EXPECT_NEAR(o.reference.position_m[0], 0.0, 1e-9);
  mocap_on_ = true;
  o = step();
  EXPECT_EQ(core_->mode(), Mode::position);
  EXPECT_TRUE(has(core_->last_event().text, "mocap back"));
  EXPECT_NEAR(o.reference.position_m[0], 0.5, 1e-9);
  run_for(2.0);
  EXPECT_EQ(core_->mode(), Mode::position);
  EXPECT_TRUE(core_->armed());
}

TEST_F(InputFailsafe, EstimateLostDuringAMocapHoldIsTheBlindDescent) {
  arm_and_hover();
  mocap_on_ = false;
  run_for(0.3);
  ASSERT_EQ(core_->mode(), Mode::mocap_hold);
  // No estimate at all any more.
  for (int i = 0; i < 100; ++i) {
    core_->cycle(t_, nullptr, nullptr);
    t_ += kPeriodNs;
  }
  EXPECT_EQ(core_->mode(), Mode::failsafe);
  EXPECT_TRUE(has(core_->last_event().text, "estimate stale or invalid"));
}

TEST_F(InputFailsafe, MocapAbsentFromTheStartIsNotJudged) {
  // An estimate without mocap stamps (a vehicle flying on another position source) never trips it.
  mocap_on_ = false;
  arm_and_hover();
  run_for(2.0);
  EXPECT_EQ(core_->mode(), Mode::position);
}

TEST_F(InputFailsafe, FollowTracksTheStreamExtrapolatedOverItsAge) {
  arm_and_hover();
  start_following();
  const CycleOutput o = run_for(1.0);
  // The reference is the newest setpoint moved on by its velocity over its age (here 0).
  const double s = secs(t_ - kPeriodNs - kStartNs);
  EXPECT_NEAR(o.reference.position_m[0], s, 1e-6);
  EXPECT_NEAR(o.reference.velocity_mps[0], 1.0, 1e-9);
  EXPECT_EQ(core_->mode(), Mode::follow);
}

TEST_F(InputFailsafe, FollowIsRefusedWithoutAFreshStream) {
  arm_and_hover();
  CommandEvent f;
  f.kind = CommandEvent::follow;
  core_->apply(f, t_);
  EXPECT_EQ(core_->mode(), Mode::position);
  EXPECT_TRUE(has(core_->last_event().text, "follow refused"));
}

TEST_F(InputFailsafe, SetpointLinkLostHoversWhereItIsThenLands) {
  arm_and_hover();
  start_following();
  run_for(1.0);
  ground_on_ = false;
  const double x_at_loss = pos_[0];
  run_for(0.2);
  EXPECT_EQ(core_->mode(), Mode::follow) << "within the setpoint timeout the stream is still followed";
  run_for(0.1);
  ASSERT_EQ(core_->mode(), Mode::setpoint_hover);
  EXPECT_TRUE(has(core_->last_event().text, "setpoint link lost"));
  CycleOutput o = step();
  // Holding where it was when the loss was noticed: moved on by at most the timeout's worth.
  EXPECT_NEAR(o.reference.position_m[0], x_at_loss + 0.25, 0.02);
  EXPECT_EQ(o.reference.velocity_mps[0], 0.0);
  const double x_hold = o.reference.position_m[0];
  const double hovered = until_mode_leaves(Mode::setpoint_hover, 3.0);
  EXPECT_NEAR(hovered, 1.0 - (0.3 - 0.25), 0.01);  // noticed 0.25 s after the loss, 0.3 s already run
  ASSERT_EQ(core_->mode(), Mode::failsafe_land);
  EXPECT_TRUE(has(core_->last_event().text, "landing"));
  for (int i = 0; i < 5000 && core_->armed(); ++i) {
    o = step();
    if (core_->armed()) {
      ASSERT_NEAR(o.reference.position_m[0], x_hold, 1e-9) << "lands where it hovered";
    }
  }
  EXPECT_FALSE(core_->armed());
  EXPECT_TRUE(has(core_->last_event().text, "landed after failsafe"));
}

TEST_F(InputFailsafe, SetpointLinkBackWhileHoveringResumesFollowing) {
  arm_and_hover();
  start_following();
  run_for(0.5);
  ground_on_ = false;
  run_for(0.5);
  ASSERT_EQ(core_->mode(), Mode::setpoint_hover);
  ground_on_ = true;
  const CycleOutput o = step();
  EXPECT_EQ(core_->mode(), Mode::follow);
  EXPECT_TRUE(has(core_->last_event().text, "setpoint link back"));
  EXPECT_NEAR(o.reference.position_m[0], secs(t_ - kPeriodNs - kStartNs), 1e-6);
}

TEST_F(InputFailsafe, HoldLastExtrapolatesTheLastReferenceForever) {
  CoreConfig c = config();
  c.setpoint_loss = SetpointLoss::hold_last;
  make_core(c);
  arm_and_hover();
  start_following();
  run_for(1.0);
  ground_on_ = false;
  const double last_x = ground_v_ * secs(t_ - kPeriodNs - kStartNs);
  run_for(0.3);
  ASSERT_EQ(core_->mode(), Mode::setpoint_extrapolate);
  EXPECT_TRUE(has(core_->last_event().text, "hold_last"));
  const CycleOutput o = run_for(5.0);
  // Seed 004's naive behaviour: the reference keeps moving away at the last velocity, no landing.
  EXPECT_NEAR(o.reference.position_m[0], last_x + 5.3, 0.01);
  EXPECT_FALSE(o.reference.landing);
  EXPECT_EQ(core_->mode(), Mode::setpoint_extrapolate);
  EXPECT_TRUE(core_->armed());
}

TEST_F(InputFailsafe, MocapLostWhileFollowingHoldsAndResumesFollowing) {
  arm_and_hover();
  start_following();
  run_for(0.5);
  mocap_on_ = false;
  run_for(0.3);
  ASSERT_EQ(core_->mode(), Mode::mocap_hold);
  mocap_on_ = true;
  step();
  EXPECT_EQ(core_->mode(), Mode::follow);
}

TEST_F(InputFailsafe, BadGroundSetpointsAreRejectedCountedAndNeverFlown) {
  arm_and_hover();
  start_following();
  run_for(0.2);
  const uint64_t before = core_->counters().ground_rejected;
  auto send = [&](GroundSetpoint g) {
    Estimate e;
    e.stamp_ns = e.sample_stamp_ns = e.mocap_sample_stamp_ns = t_;
    e.flags = 1;
    e.position_m = pos_;
    const CycleOutput o = core_->cycle(t_, &e, &g);
    t_ += kPeriodNs;
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(std::isfinite(o.reference.position_m[i]));
      EXPECT_TRUE(std::isfinite(o.reference.velocity_mps[i]));
      EXPECT_LT(std::abs(o.reference.position_m[i]), 10.0);
    }
    for (int i = 0; i < o.count; ++i) EXPECT_TRUE(std::isfinite(o.rotor_speed_radps[i]));
  };
  GroundSetpoint g;
  g.stamp_ns = t_;
  g.position_m = {kNaN, 0, 1};
  send(g);
  g.stamp_ns = t_;
  g.position_m = {0, 0, 1};
  g.velocity_mps = {std::numeric_limits<double>::infinity(), 0, 0};
  send(g);
  g.stamp_ns = t_;
  g.velocity_mps = {0, 0, 0};
  g.position_m = {5000, 0, 1};
  send(g);
  g.stamp_ns = t_;
  g.position_m = {0, 0, 1};
  g.yaw_rad = kNaN;
  send(g);
  g.yaw_rad = 0;
  g.stamp_ns = t_ + ns(10.0);  // from the future: would stay "fresh" for ever
  g.position_m = {0, 0, 1};
  send(g);
  EXPECT_EQ(core_->counters().ground_rejected - before, 5u);
  EXPECT_TRUE(has(core_->last_event().text, "ground setpoint rejected"));
  // Only bad ones arriving: the link counts as lost.
  ground_on_ = false;
  run_for(0.3);
  EXPECT_EQ(core_->mode(), Mode::setpoint_hover);
}

TEST_F(InputFailsafe, AMissionEndingInTheAirHandsOverToFollow) {
  CoreConfig c = config();
  c.follow_after_mission = true;
  make_core(c);
  flight::mission::Mission m;
  ASSERT_EQ(flight::mission::Mission::parse(
                "name: up\nitems:\n  - {type: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 3}\n  - {type: hover, duration_s: 1}\n", m),
            "");
  ground_on_ = true;
  ground_v_ = 0.0;
  pos_ = {0, 0, 0};
  run_for(0.05);
  CommandEvent start;
  start.kind = CommandEvent::start_mission;
  start.mission = &m;
  core_->apply(start, t_);
  ASSERT_EQ(core_->mode(), Mode::mission) << core_->last_event().text;
  run_for(m.duration_s() + 0.1);
  EXPECT_EQ(core_->mode(), Mode::follow) << core_->last_event().text;
  EXPECT_TRUE(core_->mission_complete());
}

TEST_F(InputFailsafe, AMissionPausesDuringAMocapHoldAndResumesWhereItWas) {
  flight::mission::Mission m;
  ASSERT_EQ(flight::mission::Mission::parse("name: line\nitems:\n  - {type: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 3}\n"
                                            "  - {type: circle, radius_m: 0.5, period_s: 4, laps: 2}\n", m),
            "");
  pos_ = {0, 0, 0};
  run_for(0.05);
  CommandEvent start;
  start.kind = CommandEvent::start_mission;
  start.mission = &m;
  core_->apply(start, t_);
  ASSERT_EQ(core_->mode(), Mode::mission);
  run_for(3.0 + 5.0);  // at full speed on the circle (after its speed-up)
  mocap_on_ = false;
  CycleOutput before = step();
  for (int i = 0; i < 500 && core_->mode() == Mode::mission; ++i) before = step();
  ASSERT_EQ(core_->mode(), Mode::mocap_hold);
  run_for(0.5);
  ASSERT_EQ(core_->mode(), Mode::mocap_hold);
  mocap_on_ = true;
  const CycleOutput o = step();
  ASSERT_EQ(core_->mode(), Mode::mission);
  // The mission's clock stood still during the hold: its reference goes on from where it was.
  // (before: the last cycle's reference, or the hold's, where the loss was noticed; a cycle's move)
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(o.reference.position_m[i], before.reference.position_m[i], 0.01) << i;
  EXPECT_GT(std::hypot(o.reference.velocity_mps[0], o.reference.velocity_mps[1]), 0.5) << "a moving reference";
}

TEST(InputFailsafeConfig, KeysAreReadAndCheckedAndUnknownOnesRefused) {
  const auto dir = std::filesystem::temp_directory_path() / ("input_failsafe_cfg_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = (dir / "flightd.yaml").string();
  auto write = [&](const std::string& failsafe) {
    std::ofstream(file) << "vehicle_model: m.yaml\nplugin: {name: pid_cascade}\nfailsafe: " << failsafe << "\nground: {follow_after_mission: true}\n";
  };
  DaemonConfig c;
  write("{mocap_timeout_s: 0.3, mocap_hold_s: 4, setpoint_timeout_s: 0.5, setpoint_land_after_s: 7, setpoint_loss: hold_last}");
  ASSERT_EQ(load_config(file, c), "");
  EXPECT_EQ(c.mocap_timeout_s, 0.3);
  EXPECT_EQ(c.mocap_hold_s, 4.0);
  EXPECT_EQ(c.setpoint_timeout_s, 0.5);
  EXPECT_EQ(c.setpoint_land_after_s, 7.0);
  EXPECT_EQ(c.setpoint_loss, SetpointLoss::hold_last);
  EXPECT_TRUE(c.follow_after_mission);
  EXPECT_EQ(validate(c), "");
  write("{setpoint_loss: keep_going}");
  EXPECT_TRUE(has(load_config(file, c), "hover or hold_last"));
  write("{mocap_timout_s: 0.3}");
  EXPECT_TRUE(has(load_config(file, c), "unknown key 'failsafe.mocap_timout_s'"));
  write("{setpoint_timeout_s: 0}");
  ASSERT_EQ(load_config(file, c), "");
  EXPECT_TRUE(has(validate(c), "setpoint_timeout_s"));
  std::filesystem::remove_all(dir);
}

}  // namespace
