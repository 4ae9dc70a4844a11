// The safety envelope and the fallback controller (daemon/safety_envelope.hpp,
// fallback_controller.hpp), flown in closed loop: FlightCore steps a hostile plugin on the true
// state of the nonlinear plant (lib/model/rigid_body), in simulated time, as a lockstep flight does
// without the processes. Whatever the plugin does, the vehicle must stay near the envelope, be
// taken over by flightd's own controller, land and disarm without crashing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "config.hpp"
#include "fault_util.hpp"
#include "flight/mission/mission.hpp"
#include "flight/model/rigid_body.hpp"
#include "flight/model/vehicle_model.hpp"
#include "flight/rt/rt_thread.hpp"
#include "flight_core.hpp"
#include "plugin_guard.hpp"
#include "plugin_loader.hpp"

namespace flight::daemon {
inline void PrintTo(Mode m, std::ostream* os) { *os << mode_name(m); }
}  // namespace flight::daemon

namespace fd = flight::daemon;
using flight::faults::contains;
using flight::faults::TempDir;

namespace {

constexpr int64_t kPeriodNs = 2'000'000;  // 500 Hz
constexpr double kDt = 0.002;

const flight::model::VehicleModel& model() {
  static const flight::model::VehicleModel m;
  return m;
}

std::unique_ptr<fd::LoadedPlugin> load(const std::string& path) {
  std::string err;
  auto p = fd::load_plugin(path, {}, fd::to_abi(model()), "", kDt, err);
  EXPECT_NE(p, nullptr) << path << ": " << err;
  return p;
}

std::string fault(const std::string& name) { return std::string(FLIGHT_FAULT_PLUGIN_DIR) + "/" + name + ".so"; }

fd::CoreConfig config() {
  fd::CoreConfig c;
  c.period_s = kDt;
  c.envelope.shape = fd::FenceShape::cylinder;
  c.envelope.radius_m = 3.0;
  c.envelope.max_altitude_m = 3.0;
  return c;
}

// What a flight did, for the assertions.
struct Flown {
  double max_height_m = 0.0, max_radius_m = 0.0, max_speed_mps = 0.0;
  double fallback_at_s = -1.0, disarmed_at_s = -1.0;
  double height_at_fallback_m = 0.0;
  bool crashed = false;
  std::string fallback_event, last_event;
};

// Plant and core in lockstep: the core sees the plant's true state as its estimate.
class EnvelopeFlight {
 public:
  explicit EnvelopeFlight(const fd::CoreConfig& cfg)
      : cfg_(cfg), plant_(model()), core_(std::make_unique<fd::FlightCore>(model(), cfg)) {}
  fd::FlightCore& core() { return *core_; }
  // flightd dies and its service manager starts another: for gap_s the rotors get no command
  // (the ESCs' own timeout has stopped them), then a new core with nothing of the old one but
  // what the resume file carries (the arming point).
  void restart(double gap_s, const fd::LoadedPlugin* p) {
    const std::array<double, 3> origin = core_->origin();
    for (double t = 0.0; t < gap_s; t += kDt) {
      plant_.step(kDt, {});
      t_ += kPeriodNs;
    }
    core_ = std::make_unique<fd::FlightCore>(model(), cfg_);
    core_->set_plugin(p);
    core_->set_resume(origin);
  }
  flight::model::RigidBodyPlant& plant() { return plant_; }

  fd::Estimate estimate() const {
    const auto& s = plant_.state();
    fd::Estimate e;
    e.stamp_ns = e.sample_stamp_ns = t_;
    e.flags = fd::kEstimateValid;
    for (int i = 0; i < 3; ++i) {
      e.position_m[static_cast<size_t>(i)] = s.position_m[i];
      e.velocity_mps[static_cast<size_t>(i)] = s.velocity_mps[i];
      e.angular_velocity_radps[static_cast<size_t>(i)] = s.omega_radps[i];
    }
    e.attitude_q = {s.attitude.w(), s.attitude.x(), s.attitude.y(), s.attitude.z()};
    return e;
  }

  fd::CycleOutput cycle() {
    const fd::Estimate e = estimate();
    const fd::CycleOutput o = core_->cycle(t_, &e);
    std::array<double, flight::model::kMaxRotors> cmd{};
    if (o.armed)
      for (int i = 0; i < o.count; ++i) cmd[static_cast<size_t>(i)] = o.rotor_speed_radps[static_cast<size_t>(i)];
    plant_.step(kDt, cmd);
    t_ += kPeriodNs;
    return o;
  }

  void settle_and_arm() {
    for (int i = 0; i < 10; ++i) cycle();
    fd::CommandEvent arm;
    arm.kind = fd::CommandEvent::arm;
    core_->apply(arm, t_);
    ASSERT_TRUE(core_->armed()) << core_->last_event().text;
  }
  // The controller flies, armed on the ground, toward a position setpoint.
  void start(const fd::LoadedPlugin* p, double x, double y, double z) {
    core_->set_plugin(p);
    ASSERT_NO_FATAL_FAILURE(settle_and_arm());
    setpoint(x, y, z);
  }
  void setpoint(double x, double y, double z) {
    fd::CommandEvent sp;
    sp.kind = fd::CommandEvent::setpoint;
    sp.position_m = {x, y, z};
    core_->apply(sp, t_);
  }

  // Flies for `seconds` or until disarmed, recording what the assertions need.
  Flown fly(double seconds, Flown f = {}) {
    const int64_t end = t_ + static_cast<int64_t>(seconds * 1e9);
    while (t_ < end) {
      (void)cycle();
      const auto& s = plant_.state();
      f.max_height_m = std::max(f.max_height_m, s.position_m.z());
      f.max_radius_m = std::max(f.max_radius_m, s.position_m.head<2>().norm());
      f.max_speed_mps = std::max(f.max_speed_mps, s.velocity_mps.norm());
      f.crashed = f.crashed || plant_.crashed();
      const std::string ev = core_->last_event().text;
      if (f.fallback_at_s < 0 && core_->mode() == fd::Mode::fallback) {
        f.fallback_at_s = static_cast<double>(t_) * 1e-9;
        f.height_at_fallback_m = s.position_m.z();
        f.fallback_event = ev;
      }
      f.last_event = ev;
      if (f.fallback_at_s >= 0 && !core_->armed()) {
        f.disarmed_at_s = static_cast<double>(t_) * 1e-9;
        break;
      }
    }
    return f;
  }
  double now_s() const { return static_cast<double>(t_) * 1e-9; }

 private:
  fd::CoreConfig cfg_;
  flight::model::RigidBodyPlant plant_;
  std::unique_ptr<fd::FlightCore> core_;
  int64_t t_ = 1'000'000'000;
};

// Every flight that the fallback takes over must end the same way: landed, disarmed, no crash.
void expect_landed_by_fallback(const Flown& f) {
  // Kept in the test's XML/JSON output: what each hostile controller cost the vehicle.
  ::testing::Test::RecordProperty("max_height_m", std::to_string(f.max_height_m));
  ::testing::Test::RecordProperty("max_radius_m", std::to_string(f.max_radius_m));
  ::testing::Test::RecordProperty("fallback_at_s", std::to_string(f.fallback_at_s));
  ::testing::Test::RecordProperty("height_at_fallback_m", std::to_string(f.height_at_fallback_m));
  ::testing::Test::RecordProperty("landed_after_s", std::to_string(f.disarmed_at_s - f.fallback_at_s));
  ::testing::Test::RecordProperty("fallback_event", f.fallback_event);
  EXPECT_GE(f.fallback_at_s, 0.0) << "the fallback never took over; last event: " << f.last_event;
  EXPECT_GE(f.disarmed_at_s, 0.0) << "not disarmed; last event: " << f.last_event;
  EXPECT_FALSE(f.crashed);
  EXPECT_TRUE(contains(f.last_event, "landed after fallback"));
}

TEST(SafetyEnvelope, AbsurdOutputFromTheStartIsTakenOverBeforeTheVehicleClimbs) {
  auto p = load(fault("huge_initial"));
  ASSERT_NE(p, nullptr);
  EnvelopeFlight flight(config());
  ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1));
  const Flown f = flight.fly(30.0);
  expect_landed_by_fallback(f);
  EXPECT_TRUE(contains(f.fallback_event, "what the rotors can give"));
  // Ten cycles of full thrust (20 ms) cannot lift the vehicle far; 63 m was the climb without it.
  EXPECT_LT(f.max_height_m, 0.5);
  EXPECT_EQ(flight.core().counters().fallbacks, 1u);
}

TEST(SafetyEnvelope, AbsurdOutputAfterAWhileIsTakenOverWithinCentimetres) {
  auto p = load(fault("huge_later"));
  ASSERT_NE(p, nullptr);
  EnvelopeFlight flight(config());
  ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1));
  const Flown f = flight.fly(30.0);
  expect_landed_by_fallback(f);
  // Step 401 is 0.8 s into the climb; the rollback of a swap's window allowed 4.3 m.
  EXPECT_LT(f.max_height_m, 1.3);
}

TEST(SafetyEnvelope, AControllerThatDriftsAwayIsStoppedAtTheFence) {
  auto p = load(fault("drift"));
  ASSERT_NE(p, nullptr);
  EnvelopeFlight flight(config());
  ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1));
  const Flown f = flight.fly(60.0);
  expect_landed_by_fallback(f);
  EXPECT_TRUE(contains(f.fallback_event, "geofence"));
  EXPECT_LT(f.max_radius_m, 3.0 + 0.5) << "the fence is 3 m; the drift is 0.3 m/s";
  // The fallback brings it back inside before it lands.
  EXPECT_LT(flight.plant().state().position_m.head<2>().norm(), 3.0);
}

TEST(SafetyEnvelope, AFlyAwayUpwardIsStoppedAtTheCeiling) {
  auto p = load(fault("climb"));
  ASSERT_NE(p, nullptr);
  EnvelopeFlight flight(config());
  ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1));
  const Flown f = flight.fly(60.0);
  expect_landed_by_fallback(f);
  EXPECT_TRUE(contains(f.fallback_event, "altitude"));
  EXPECT_LT(f.max_height_m, 3.0 + 0.5);
}

TEST(SafetyEnvelope, TiltAndSpeedBeyondTheEnvelopeHandOverAndTheFallbackRecovers) {
  for (const bool tilt : {true, false}) {
    SCOPED_TRACE(tilt ? "tilt" : "speed");
    auto p = load(FLIGHT_PID_CASCADE_SO);
    ASSERT_NE(p, nullptr);
    fd::CoreConfig cfg = config();
    cfg.envelope.max_speed_mps = 3.0;
    EnvelopeFlight flight(cfg);
    ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1.5));
    Flown f = flight.fly(5.0);
    ASSERT_LT(f.fallback_at_s, 0.0) << "a healthy hover must not trip the envelope: " << f.fallback_event;
    // A blow no controller was asked for: 70 degrees of roll, or 4 m/s sideways (the limit is 3).
    auto& s = flight.plant().state();
    if (tilt) s.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(70 * M_PI / 180, Eigen::Vector3d::UnitX()));
    else s.velocity_mps = Eigen::Vector3d(0.0, 4.0, 0.0);
    f = flight.fly(30.0);
    expect_landed_by_fallback(f);
    EXPECT_TRUE(contains(f.fallback_event, tilt ? "tilt" : "speed"));
  }
}

TEST(SafetyEnvelope, NonFiniteOutputIsLandedByTheFallbackNotDroppedBlind) {
  auto p = load(fault("nan_later"));
  ASSERT_NE(p, nullptr);
  EnvelopeFlight flight(config());
  ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1));
  const Flown f = flight.fly(30.0);
  expect_landed_by_fallback(f);
  EXPECT_TRUE(contains(f.fallback_event, "unusable"));
  EXPECT_GT(f.height_at_fallback_m, 0.8) << "the NaNs begin 2 s into the flight, in the hover";
}

// A controller that crashes (SIGSEGV in its 101st step) or calls exit(0) in flight: the guard
// brings the call back as a failure, no plugin is called again, the fallback lands the vehicle and
// arming is refused until a restart.
void exit_from_inside() { fd::PluginGuard::on_exit_inside(); }

TEST(SafetyEnvelope, AControllerThatCrashesOrExitsInFlightIsLandedByTheFallback) {
  fd::PluginGuard::install();
  fd::PluginGuard::prepare_thread();
  std::atexit(exit_from_inside);  // as flightd registers its own: last, so it runs first
  for (const char* name : {"segv_step", "exit_step"}) {
    SCOPED_TRACE(name);
    auto p = load(fault(name));
    ASSERT_NE(p, nullptr);
    EnvelopeFlight flight(config());
    ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1));
    const Flown f = flight.fly(30.0);
    expect_landed_by_fallback(f);
    EXPECT_TRUE(contains(f.fallback_event, "controller crashed in step()"));
    EXPECT_TRUE(contains(f.fallback_event, std::string(name) == "segv_step" ? "SIGSEGV" : "exit()"));
    EXPECT_EQ(flight.core().counters().plugin_crashes, 1u);
    // Step 101 is 0.2 s after arming, on the way up: the fall it caused is what was lost.
    EXPECT_FALSE(f.crashed);
    fd::CommandEvent arm;
    arm.kind = fd::CommandEvent::arm;
    flight.core().apply(arm, static_cast<int64_t>(flight.now_s() * 1e9));
    EXPECT_FALSE(flight.core().armed());
    EXPECT_TRUE(contains(flight.core().last_result().text.text, "crashed"));
    // Not unloaded: a library that crashed is not called again, not even to destroy it.
    (void)p.release();
  }
}

// The same crash in a hover at 1 m: what the vehicle loses between the crash and the fallback's
// hold (the fallback takes over in the cycle of the crash).
TEST(SafetyEnvelope, ACrashInTheHoverCostsCentimetres) {
  fd::PluginGuard::install();
  fd::PluginGuard::prepare_thread();
  auto p = load(fault("segv_hover"));
  ASSERT_NE(p, nullptr);
  EnvelopeFlight flight(config());
  ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1));
  Flown f = flight.fly(5.9);
  ASSERT_LT(f.fallback_at_s, 0.0);
  ASSERT_NEAR(flight.plant().state().position_m.z(), 1.0, 0.02) << "hovering before the crash";
  // From the crash on: the lowest point during the hold (the landing starts 2 s later).
  double lowest = 1.0;
  for (int i = 0; i < 1000; ++i) {
    f = flight.fly(0.002, f);
    lowest = std::min(lowest, flight.plant().state().position_m.z());
  }
  ASSERT_GE(f.fallback_at_s, 0.0);
  EXPECT_TRUE(contains(f.fallback_event, "SIGSEGV"));
  ::testing::Test::RecordProperty("height_lost_m", std::to_string(1.0 - lowest));
  EXPECT_LT(1.0 - lowest, 0.05) << "height lost in the 2 s after the crash";
  f = flight.fly(30.0, f);
  expect_landed_by_fallback(f);
  (void)p.release();
}

// flightd itself ends in a hover at 1 m (a crash on another thread, an _exit() in a plugin) and
// a new flightd starts with the resume file: whatever the gap without commands cost, the new one
// catches the vehicle on its fallback and lands it. The gaps: lockstep (time stands still while
// no command comes) and real time, where the simulated ESCs stop 0.2 s after the last command.
TEST(SafetyEnvelope, AFlightdRestartedInFlightCatchesTheVehicleAndLandsIt) {
  // From 1 m, 0.3 s without commands is not survivable here: the rotors spin down, then up again
  // (their lag), and the vehicle reaches the ground first (measured, docs/safety.md).
  double lost_before = -1.0;
  for (const double gap_s : {0.0, 0.1, 0.2}) {
    SCOPED_TRACE("gap " + std::to_string(gap_s) + " s");
    auto p = load(FLIGHT_PID_CASCADE_SO);
    ASSERT_NE(p, nullptr);
    EnvelopeFlight flight(config());
    ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1));
    Flown f = flight.fly(6.0);
    ASSERT_LT(f.fallback_at_s, 0.0);
    const double z0 = flight.plant().state().position_m.z();
    ASSERT_NEAR(z0, 1.0, 0.02) << "hovering before the restart";
    flight.restart(gap_s, p.get());
    double lowest = z0;
    for (int i = 0; i < 1000; ++i) {  // 2 s: the fallback's hold, before its landing
      f = flight.fly(0.002, f);
      lowest = std::min(lowest, flight.plant().state().position_m.z());
    }
    ASSERT_GE(f.fallback_at_s, 0.0) << "the new core did not take over; last event: " << f.last_event;
    EXPECT_TRUE(contains(f.fallback_event, "resumed after a restart in flight"));
    ::testing::Test::RecordProperty("height_lost_m_gap_" + std::to_string(static_cast<int>(gap_s * 1000)) + "ms",
                                    std::to_string(z0 - lowest));
    std::printf("restart after %.1f s without commands: %.3f m lost\n", gap_s, z0 - lowest);
    if (gap_s == 0.0) EXPECT_LT(z0 - lowest, 0.02) << "height lost with no gap";
    EXPECT_GT(z0 - lowest, lost_before) << "a longer gap costs more height";
    lost_before = z0 - lowest;
    f = flight.fly(30.0, f);
    expect_landed_by_fallback(f);
  }
}

TEST(SafetyEnvelope, AFlightdRestartedOnTheGroundStaysDisarmedAndDoesNotAutostart) {
  auto p = load(FLIGHT_PID_CASCADE_SO);
  ASSERT_NE(p, nullptr);
  flight::mission::Mission m;
  ASSERT_EQ(flight::mission::Mission::parse("name: up\nitems:\n  - {type: takeoff, altitude_m: 1, duration_s: 3}\n", m), "");
  EnvelopeFlight flight(config());
  flight.core().set_plugin(p.get());
  flight.core().set_autostart(&m);
  flight.core().set_resume({0.0, 0.0, 0.0});
  bool armed = false;
  for (int i = 0; i < 1000; ++i) armed = flight.cycle().armed || armed;
  EXPECT_FALSE(armed);
  EXPECT_TRUE(contains(flight.core().last_event().text, "on the ground"));
  EXPECT_LT(flight.plant().state().position_m.z(), 0.01);
}

TEST(SafetyEnvelope, ASlowControllerIsTakenOverByTheWatchdog) {
  auto p = load(fault("slow"));
  ASSERT_NE(p, nullptr);
  fd::CoreConfig cfg = config();
  cfg.watchdog_on = true;
  EnvelopeFlight flight(cfg);
  flight.core().set_plugin(p.get());
  flight.core().set_step_clock(&flight::rt::monotonic_ns);
  ASSERT_NO_FATAL_FAILURE(flight.settle_and_arm());
  flight.setpoint(0, 0, 1);
  const Flown f = flight.fly(30.0);
  expect_landed_by_fallback(f);
  EXPECT_TRUE(contains(f.fallback_event, "watchdog"));
  EXPECT_TRUE(contains(f.fallback_event, "5 times in a row"));
}

TEST(SafetyEnvelope, LateCyclesInARowHandOverInRealTimeOnly) {
  for (const bool realtime : {true, false}) {
    SCOPED_TRACE(realtime ? "real time" : "lockstep");
    auto p = load(FLIGHT_PID_CASCADE_SO);
    ASSERT_NE(p, nullptr);
    fd::CoreConfig cfg = config();
    cfg.watchdog_on = realtime;
    EnvelopeFlight flight(cfg);
    ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1));
    Flown f = flight.fly(3.0);
    flight.core().set_overruns_in_a_row(cfg.watchdog.max_overruns - 1);
    f = flight.fly(0.1, f);
    EXPECT_LT(f.fallback_at_s, 0.0) << "one short of the limit";
    flight.core().set_overruns_in_a_row(cfg.watchdog.max_overruns);
    f = flight.fly(30.0, f);
    if (realtime) {
      expect_landed_by_fallback(f);
      EXPECT_TRUE(contains(f.fallback_event, "cycles late in a row"));
    } else {
      EXPECT_LT(f.fallback_at_s, 0.0) << "in lockstep the simulator waits: lateness cannot lose the vehicle";
    }
  }
}

TEST(SafetyEnvelope, TheFallbackHoldsInsideTheFenceThenLandsThere) {
  // Found 3.5 m out of a 3 m fence at 2 m height (the estimate jumps there): held 0.5 m inside the
  // wall, then landed at that point.
  auto p = load(FLIGHT_PID_CASCADE_SO);
  ASSERT_NE(p, nullptr);
  EnvelopeFlight flight(config());
  ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 2.0, 0, 2));
  Flown f = flight.fly(10.0);
  ASSERT_LT(f.fallback_at_s, 0.0) << f.fallback_event;
  flight.plant().state().position_m.x() = 3.5;
  f = flight.fly(40.0);
  expect_landed_by_fallback(f);
  EXPECT_NEAR(flight.plant().state().position_m.x(), 2.5, 0.2);
  EXPECT_NEAR(flight.plant().state().position_m.y(), 0.0, 0.2);
}

TEST(SafetyEnvelope, MissionsAndSetpointsOutsideTheFenceAreRefused) {
  auto p = load(FLIGHT_PID_CASCADE_SO);
  ASSERT_NE(p, nullptr);
  EnvelopeFlight flight(config());
  ASSERT_NO_FATAL_FAILURE(flight.start(p.get(), 0, 0, 1));
  (void)flight.fly(3.0);
  flight.setpoint(10, 0, 1);
  EXPECT_TRUE(contains(flight.core().last_result().text.text, "setpoint refused: outside the geofence"));
  flight.setpoint(0, 0, 4);
  EXPECT_TRUE(contains(flight.core().last_result().text.text, "altitude"));

  flight::mission::Mission far, high, circle;
  ASSERT_EQ(flight::mission::Mission::parse(
                "name: far\nitems:\n  - {type: takeoff, altitude_m: 1, duration_s: 3}\n"
                "  - {type: goto, position_m: [5, 0, 1], duration_s: 5}\n",
                far),
            "");
  ASSERT_EQ(flight::mission::Mission::parse("name: high\nitems:\n  - {type: takeoff, altitude_m: 3.5, duration_s: 8}\n", high), "");
  // Its points are all inside; the circle through the start point crosses the wall.
  ASSERT_EQ(flight::mission::Mission::parse(
                "name: circle\nitems:\n  - {type: takeoff, altitude_m: 1, duration_s: 3}\n"
                "  - {type: goto, position_m: [-2, 0, 1], duration_s: 3}\n"
                "  - {type: circle, radius_m: 1, period_s: 4, laps: 1}\n",
                circle),
            "");
  EXPECT_TRUE(contains(fd::mission_points_outside_fence(far, config().envelope), "item 2"));
  EXPECT_EQ(fd::mission_points_outside_fence(high, config().envelope), "") << "a takeoff climbs from where it starts";
  EXPECT_EQ(fd::mission_points_outside_fence(circle, config().envelope), "");
  for (const auto* m : {&far, &high, &circle}) {
    fd::CommandEvent start;
    start.kind = fd::CommandEvent::start_mission;
    start.mission = m;
    flight.core().apply(start, static_cast<int64_t>(flight.now_s() * 1e9));
    EXPECT_TRUE(contains(flight.core().last_result().text.text, "mission refused: it leaves the geofence")) << m->name();
    EXPECT_EQ(flight.core().mode(), fd::Mode::position);
  }
}

TEST(SafetyEnvelope, ConfigReadsTheEnvelopeAndRefusesNonsenseNamingTheKey) {
  TempDir dir;
  auto load_text = [&](const std::string& text, fd::DaemonConfig& c) {
    const std::string path = dir.file("flightd.yaml");
    std::ofstream(path) << "vehicle_model: m.yaml\nplugin: {name: pid_cascade}\n" << text;
    const std::string e = fd::load_config(path, c);
    return e.empty() ? fd::validate(c) : e;
  };
  fd::DaemonConfig c;
  ASSERT_EQ(load_text("envelope: {shape: box, min_m: [-2, -3], max_m: [2, 3], max_altitude_m: 2.5, max_tilt_deg: 45}\n"
                      "watchdog: {max_slow_steps: 3}\n",
                      c),
            "");
  EXPECT_EQ(c.envelope.shape, fd::FenceShape::box);
  EXPECT_DOUBLE_EQ(c.envelope.min_m[1], -3.0);
  EXPECT_DOUBLE_EQ(c.envelope.max_altitude_m, 2.5);
  EXPECT_NEAR(c.envelope.max_tilt_rad, M_PI / 4, 1e-12);
  EXPECT_EQ(c.watchdog.max_slow_steps, 3);

  EXPECT_TRUE(contains(load_text("envelope: {radius: 5}\n", c), "unknown key 'envelope.radius'"));
  EXPECT_TRUE(contains(load_text("envelope: {radius_m: five}\n", c), "envelope.radius_m must be a number, not 'five'"));
  EXPECT_TRUE(contains(load_text("envelope: {shape: sphere}\n", c), "cylinder or box"));
  EXPECT_TRUE(contains(load_text("envelope: {shape: box, min_m: [2, 0], max_m: [1, 1]}\n", c), "below its max_m"));
  EXPECT_TRUE(contains(load_text("envelope: {max_tilt_deg: 120}\n", c), "max_tilt_deg"));
  EXPECT_TRUE(contains(load_text("envelope: {radius_m: .nan}\n", c), "radius_m"));
  EXPECT_TRUE(contains(load_text("watchdog: {max_overruns: 100000}\n", c), "watchdog.max_overruns"));
  // The values the issue found accepted.
  EXPECT_TRUE(contains(load_text("failsafe: {estimate_timeout_s: 1e9}\n", c), "failsafe.estimate_timeout_s"));
  EXPECT_TRUE(contains(load_text("rt: {cpu: 4095}\n", c), "rt.cpu 4095"));
  EXPECT_TRUE(contains(load_text("rt: {cpu: -7}\n", c), "rt.cpu"));
  EXPECT_TRUE(contains(load_text("loop_rate_hz: fast\n", c), "loop_rate_hz must be a number, not 'fast'"));
  EXPECT_TRUE(contains(load_text("failsafe: {descent_s: [1, 2]}\n", c), "failsafe.descent_s must be a number, not a list"));
  EXPECT_TRUE(contains(load_text("rt: {priority: 80, cpus: 1}\n", c), "unknown key 'rt.cpus'"));
  EXPECT_TRUE(contains(load_text("dds: {domain_id: -1}\n", c), "dds.domain_id"));
}

}  // namespace
