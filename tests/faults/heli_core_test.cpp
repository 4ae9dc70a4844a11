// The 2-DOF helicopter of seed 002 as a flightd vehicle (daemon/heli_core.cpp): motor voltages
// passed through within the model's limits, non-finite output never reaching the motors, the
// failsafe that ramps the voltages to 0 V and disarms (no hover, no landing), the step file's
// references in the plugin input (ABI 1.1's ref_pitch_rad), and plugins for the other kind of
// vehicle refused with a clear message. Also: a plugin built against ABI 1.0 still loads and flies.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <memory>
#include <ostream>
#include <string>

#include <Eigen/Geometry>

#include "../faults/plugins/abi_1_0.h"
#include "fault_util.hpp"
#include "flight/mission/attitude_steps.hpp"
#include "flight/model/heli2dof.hpp"
#include "flight/model/vehicle_model.hpp"
#include "flight_core.hpp"
#include "plugin_loader.hpp"

namespace flight::daemon {
inline void PrintTo(Mode m, std::ostream* os) { *os << mode_name(m); }
}  // namespace flight::daemon

using flight::daemon::CommandEvent;
using flight::daemon::CoreConfig;
using flight::daemon::CycleOutput;
using flight::daemon::Estimate;
using flight::daemon::FlightCore;
using flight::daemon::LoadedPlugin;
using flight::daemon::Mode;
using flight::faults::contains;

namespace {

constexpr int64_t kPeriodNs = 2'000'000;
constexpr int64_t kStartNs = 1'000'000'000;
const std::string kHeliVolts = std::string(FLIGHT_FAULT_PLUGIN_DIR) + "/heli_volts.so";
const std::string kAbi10 = std::string(FLIGHT_FAULT_PLUGIN_DIR) + "/abi_1_0.so";

const flight::model::VehicleModel& heli() {
  static const flight::model::VehicleModel m = [] {
    flight::model::VehicleModel v;
    const std::string err = flight::model::load_any_vehicle_model(FLIGHT_SOURCE_DIR "/deploy/models/heli2dof.yaml", v);
    EXPECT_EQ(err, "");
    return v;
  }();
  return m;
}
const flight::model::VehicleModel& quad() {
  static const flight::model::VehicleModel m;
  return m;
}

CoreConfig config() {
  CoreConfig c;
  c.estimate_timeout_s = 0.1;
  c.failsafe_descent_s = 1.0;
  c.period_s = 0.002;
  return c;
}

std::unique_ptr<LoadedPlugin> load(const std::string& path, const flight::model::VehicleModel& v, const std::string& params,
                                   std::string& err) {
  return flight::daemon::load_plugin(path, {}, flight::daemon::to_abi(v), params, 0.002, err);
}

// The helicopter at rest at pitch 0 and yaw 0 on its pivot (yaw-then-pitch quaternion).
Estimate at(int64_t t_ns, double pitch = 0.0, double yaw = 0.0) {
  Estimate e;
  e.stamp_ns = e.sample_stamp_ns = t_ns;
  e.flags = 1u;
  e.position_m = {0.0, 0.0, 0.5};
  const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()));
  e.attitude_q = {q.w(), q.x(), q.y(), q.z()};
  return e;
}

class HeliCore : public ::testing::Test {
 protected:
  void start(const std::string& plugin_path, const std::string& params) {
    std::string err;
    plugin_ = load(plugin_path, heli(), params, err);
    ASSERT_NE(plugin_, nullptr) << err;
    core_ = std::make_unique<FlightCore>(heli(), config());
    core_->set_plugin(plugin_.get());
    ASSERT_TRUE(core_->is_heli());
    for (int i = 0; i < 5; ++i) step();
    CommandEvent arm;
    arm.kind = CommandEvent::arm;
    core_->apply(arm, t_);
    ASSERT_TRUE(core_->armed()) << core_->last_event().text;
  }
  CycleOutput step(bool with_estimate = true) {
    const Estimate e = at(t_);
    CycleOutput o = core_->cycle(t_, with_estimate ? &e : nullptr);
    core_->controller_switch().shadow_step();  // as the loop does, once the output has gone out
    t_ += kPeriodNs;
    return o;
  }
  std::unique_ptr<LoadedPlugin> plugin_;
  std::unique_ptr<FlightCore> core_;
  int64_t t_ = kStartNs;
};

TEST_F(HeliCore, PassesVoltagesThroughWithoutAMixer) {
  start(kHeliVolts, "{vp: 12.5, vy: -3.5, nan_after: 0}");
  const CycleOutput o = step();
  ASSERT_TRUE(o.armed);
  ASSERT_EQ(o.count, 2);
  EXPECT_DOUBLE_EQ(o.rotor_speed_radps[0], 12.5);
  EXPECT_DOUBLE_EQ(o.rotor_speed_radps[1], -3.5);
  EXPECT_EQ(core_->mode(), Mode::armed_idle);
}

TEST_F(HeliCore, ClampsVoltagesToTheModelsLimits) {
  start(kHeliVolts, "{vp: 30, vy: -99, nan_after: 0}");
  const CycleOutput o = step();
  ASSERT_EQ(o.count, 2);
  EXPECT_DOUBLE_EQ(o.rotor_speed_radps[0], heli().heli.voltage_max_v[0]);
  EXPECT_DOUBLE_EQ(o.rotor_speed_radps[1], -heli().heli.voltage_max_v[1]);
  EXPECT_GT(core_->counters().saturated, 0u);
}

TEST_F(HeliCore, NonFiniteOutputNeverReachesTheMotorsThenRampsDownAndDisarms) {
  start(kHeliVolts, "{vp: 10, vy: 4, nan_after: 19}");  // NaN from the 19th step() on
  CycleOutput o;
  for (int i = 0; i < 18; ++i) o = step();
  ASSERT_DOUBLE_EQ(o.rotor_speed_radps[0], 10.0);
  // Four unusable outputs: the last good voltages are held.
  for (int i = 0; i < 4; ++i) {
    o = step();
    ASSERT_TRUE(std::isfinite(o.rotor_speed_radps[0]) && std::isfinite(o.rotor_speed_radps[1]));
    EXPECT_DOUBLE_EQ(o.rotor_speed_radps[0], 10.0);
    EXPECT_DOUBLE_EQ(o.rotor_speed_radps[1], 4.0);
  }
  // The fifth: failsafe, the voltages ramp down from the last good ones to 0 V.
  o = step();
  EXPECT_EQ(core_->mode(), Mode::failsafe);
  EXPECT_TRUE(contains(core_->last_event().text, "controller output unusable"));
  EXPECT_TRUE(contains(core_->last_event().text, "ramping the motor voltages to 0 V"));
  double prev = o.rotor_speed_radps[0];
  int cycles = 0;
  while (core_->armed() && cycles < 1000) {
    o = step();
    ++cycles;
    ASSERT_TRUE(std::isfinite(o.rotor_speed_radps[0]) && std::isfinite(o.rotor_speed_radps[1]));
    if (o.armed) {
      EXPECT_LE(o.rotor_speed_radps[0], prev + 1e-12);
      EXPECT_GE(o.rotor_speed_radps[0], 0.0);
      prev = o.rotor_speed_radps[0];
    }
  }
  EXPECT_FALSE(core_->armed());
  EXPECT_NEAR(cycles, 500, 2);  // failsafe.descent_s = 1 s at 500 Hz
  EXPECT_LT(prev, 0.1);
  EXPECT_TRUE(contains(core_->last_event().text, "disarmed"));
}

TEST_F(HeliCore, LostEstimateRampsTheVoltagesToZeroAndDisarmsNeverHoverOrLand) {
  start(kHeliVolts, "{vp: 12, vy: -4, nan_after: 0}");
  for (int i = 0; i < 50; ++i) step();
  CycleOutput o;
  int cycles = 0;
  while (core_->mode() != Mode::failsafe && cycles < 200) {
    o = step(false);
    ++cycles;
  }
  ASSERT_EQ(core_->mode(), Mode::failsafe);
  EXPECT_NEAR(cycles * 0.002, config().estimate_timeout_s, 0.005);
  EXPECT_TRUE(contains(core_->last_event().text, "estimate stale or invalid"));
  EXPECT_TRUE(contains(core_->last_event().text, "ramping"));
  // Halfway through the ramp: half the voltages; at the end: disarmed at 0 V.
  for (int i = 0; i < 249; ++i) o = step(false);
  EXPECT_NEAR(o.rotor_speed_radps[0], 6.0, 0.1);
  EXPECT_NEAR(o.rotor_speed_radps[1], -2.0, 0.05);
  for (int i = 0; i < 260 && core_->armed(); ++i) o = step(false);
  EXPECT_FALSE(core_->armed());
  EXPECT_FALSE(o.armed);
  // An estimate coming back does not re-arm.
  o = step(true);
  EXPECT_FALSE(o.armed);
}

TEST_F(HeliCore, LandRequestRampsDownToo) {
  start(kHeliVolts, "{vp: 12, vy: -4, nan_after: 0}");
  step();
  CommandEvent land;
  land.kind = CommandEvent::land;
  core_->apply(land, t_);
  EXPECT_EQ(core_->mode(), Mode::failsafe_land);
  for (int i = 0; i < 600 && core_->armed(); ++i) step();
  EXPECT_FALSE(core_->armed());
}

TEST_F(HeliCore, RefusesPositionSetpointsAndFollow) {
  start(kHeliVolts, "{vp: 12, vy: -4, nan_after: 0}");
  CommandEvent sp;
  sp.kind = CommandEvent::setpoint;
  sp.position_m = {0, 0, 1};
  core_->apply(sp, t_);
  EXPECT_TRUE(contains(core_->last_result().text.text, "setpoint refused"));
  EXPECT_EQ(core_->mode(), Mode::armed_idle);
  CommandEvent f;
  f.kind = CommandEvent::follow;
  core_->apply(f, t_);
  EXPECT_TRUE(contains(core_->last_result().text.text, "follow refused"));
}

TEST_F(HeliCore, StepFileReferencesReachThePluginAsPitchAndYaw) {
  flight::mission::AttitudeSteps steps;
  ASSERT_EQ(flight::mission::AttitudeSteps::parse("name: t\nkind: attitude_steps\nduration_s: 2\nsteps:\n"
                                                  "  - {t_s: 0, pitch_rad: 0, yaw_rad: 0}\n"
                                                  "  - {t_s: 0.5, pitch_rad: 0.2}\n  - {t_s: 1, yaw_rad: -0.5}\n",
                                                  steps),
            "");
  start(kHeliVolts, "{vp: 12, vy: -4, nan_after: 0}");
  CommandEvent ev;
  ev.kind = CommandEvent::start_mission;
  ev.attitude_steps = &steps;
  core_->apply(ev, t_);
  ASSERT_EQ(core_->mode(), Mode::mission);
  CycleOutput o;
  for (int i = 0; i < 300; ++i) o = step();  // 0.6 s
  EXPECT_EQ(core_->last_input().struct_size, sizeof(flight_plugin_input));
  EXPECT_DOUBLE_EQ(core_->last_input().ref_pitch_rad, 0.2);
  EXPECT_DOUBLE_EQ(core_->last_input().ref_yaw_rad, 0.0);
  EXPECT_EQ(o.reference.phase, 1);
  for (int i = 0; i < 300; ++i) o = step();  // 1.2 s
  EXPECT_DOUBLE_EQ(core_->last_input().ref_pitch_rad, 0.2);
  EXPECT_DOUBLE_EQ(core_->last_input().ref_yaw_rad, -0.5);
  EXPECT_EQ(o.reference.phase, 2);
  for (int i = 0; i < 450; ++i) o = step();  // past the end: held, armed, complete
  EXPECT_TRUE(core_->mission_complete());
  EXPECT_TRUE(core_->armed());
  EXPECT_EQ(core_->mode(), Mode::position);
  EXPECT_DOUBLE_EQ(core_->last_input().ref_pitch_rad, 0.2);
  EXPECT_DOUBLE_EQ(core_->last_input().ref_yaw_rad, -0.5);
}

TEST(HeliPluginMismatch, QuadrotorPluginRefusedOnAHeliModel) {
  std::string err;
  auto p = load(FLIGHT_PID_CASCADE_SO, heli(), "", err);
  EXPECT_EQ(p, nullptr);
  EXPECT_TRUE(contains(err, "2-DOF helicopter"));
  EXPECT_TRUE(contains(err, "pid_cascade"));
}

TEST(HeliPluginMismatch, HeliPluginRefusedOnAQuadrotorModel) {
  for (const std::string& path : {kHeliVolts, std::string(FLIGHT_HELI_LPF_PID_SO)}) {
    std::string err;
    auto p = load(path, quad(), "{vp: 12, vy: -4, nan_after: 0}", err);
    EXPECT_EQ(p, nullptr) << path;
    EXPECT_TRUE(contains(err, "motor voltages"));
    EXPECT_TRUE(contains(err, "multirotor"));
  }
}

TEST(HeliModelFile, FlightdReadsBothKindsAndTheMultirotorLoaderStillRefusesAHeli) {
  EXPECT_EQ(heli().kind, flight::model::VehicleKind::heli2dof);
  EXPECT_EQ(heli().rotor_count, 2);
  EXPECT_DOUBLE_EQ(heli().heli.kp1_nm_per_v, 0.204);
  flight::model::VehicleModel q;
  EXPECT_EQ(flight::model::load_any_vehicle_model(FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml", q), "");
  EXPECT_EQ(q.kind, flight::model::VehicleKind::multirotor);
  EXPECT_NE(flight::model::load_vehicle_model(FLIGHT_SOURCE_DIR "/deploy/models/heli2dof.yaml", q), "");
  const flight_vehicle v = flight::daemon::to_abi(heli());
  EXPECT_EQ(v.vehicle_kind, FLIGHT_VEHICLE_HELI2DOF);
  EXPECT_DOUBLE_EQ(v.heli_voltage_max_v[0], 24.0);
  EXPECT_DOUBLE_EQ(v.heli_ky2_nm_per_v, 0.072);
}

// The helicopter LPF-PID plugin: trim at rest, and an exact handover.
TEST(Heli2DofLpfPidPlugin, HoldsTrimAtRestAndHandsOverExactly) {
  std::string err;
  auto p = load(FLIGHT_HELI_LPF_PID_SO, heli(), "", err);
  ASSERT_NE(p, nullptr) << err;
  EXPECT_EQ(p->entry().output_kind, FLIGHT_OUTPUT_MOTOR_VOLTAGE);
  EXPECT_EQ(p->entry().abi_minor, static_cast<uint32_t>(FLIGHT_PLUGIN_ABI_MINOR));
  flight_plugin_input in{};
  in.struct_size = sizeof(in);
  in.flags = FLIGHT_INPUT_ARMED;
  in.dt_s = 0.002;
  const Estimate e = at(0, 0.0, 0.3);
  for (int i = 0; i < 4; ++i) in.attitude_q[i] = e.attitude_q[static_cast<size_t>(i)];
  in.ref_yaw_rad = 0.3;
  flight_plugin_output out{};
  out.struct_size = sizeof(out);
  ASSERT_EQ(p->step(in, out), FLIGHT_PLUGIN_OK);
  ASSERT_EQ(out.count, 2u);
  const auto trim = flight::model::heli2dof_trim(heli().heli, 0.0);
  EXPECT_NEAR(out.values[0], trim[0], 1e-9);
  EXPECT_NEAR(out.values[1], trim[1], 1e-9);
  // Moving, off its reference: handover to applied voltages, the next step gives exactly them.
  const Estimate m = at(0, 0.1, 0.5);
  for (int i = 0; i < 4; ++i) in.attitude_q[i] = m.attitude_q[static_cast<size_t>(i)];
  in.angular_velocity_radps[1] = -0.2;  // pitch rising at 0.2 rad/s
  in.angular_velocity_radps[2] = 0.1;
  // Close to its references, so that the integrals needed stay inside their limits (10 V).
  in.ref_pitch_rad = 0.12;
  in.ref_yaw_rad = 0.48;
  flight_plugin_output applied{};
  applied.struct_size = sizeof(applied);
  applied.count = 2;
  applied.values[0] = 14.0;
  applied.values[1] = -1.0;
  ASSERT_EQ(p->entry().handover(p->instance(), &in, &applied), FLIGHT_PLUGIN_OK);
  ASSERT_NE(p->step(in, out), FLIGHT_PLUGIN_ERROR);
  EXPECT_NEAR(out.values[0], 14.0, 1e-9);
  EXPECT_NEAR(out.values[1], -1.0, 1e-9);
}

// Hot-swap on the helicopter: the switch handles two voltages (not four thrust/torque values), the
// switch cycle repeats the voltages in force, and the difference fades. From a fixed-voltage
// controller to heli2dof_lpf_pid with the in-process gains, then to the same plugin with softer
// pitch gains.
TEST_F(HeliCore, HotSwapIsBumplessOnTheMotorVoltages) {
  start(kHeliVolts, "{vp: 12.4, vy: -3.6, nan_after: 0}");
  std::string err;
  auto pid = load(FLIGHT_HELI_LPF_PID_SO, heli(), "", err);
  ASSERT_NE(pid, nullptr) << err;
  auto soft = load(FLIGHT_HELI_LPF_PID_SO, heli(), "pitch: {kp: 30, ki: 20, kd: 2.5}\n", err);
  ASSERT_NE(soft, nullptr) << err;
  flight::daemon::SwapPolicy policy;
  policy.shadow_cycles = 20;
  policy.blend_cycles = 50;
  policy.window_cycles = 100;
  policy.motor_voltage = true;
  policy.max_voltage_v = heli().heli.voltage_max_v;
  for (const LoadedPlugin* next : {static_cast<const LoadedPlugin*>(pid.get()), static_cast<const LoadedPlugin*>(soft.get())}) {
    for (int i = 0; i < 150; ++i) step();
    ASSERT_TRUE(core_->controller_switch().offer(next, policy, 1));
    CycleOutput before = step(), o = before;
    for (int i = 0; i < 100 && core_->plugin() != next; ++i) {
      before = o;
      o = step();
    }
    ASSERT_EQ(core_->plugin(), next);
    EXPECT_DOUBLE_EQ(o.rotor_speed_radps[0], before.rotor_speed_radps[0]);
    EXPECT_DOUBLE_EQ(o.rotor_speed_radps[1], before.rotor_speed_radps[1]);
    double worst = 0.0;
    for (int i = 0; i < 60; ++i) {
      const CycleOutput prev = o;
      o = step();
      for (size_t k = 0; k < 2; ++k) worst = std::max(worst, std::abs(o.rotor_speed_radps[k] - prev.rotor_speed_radps[k]));
    }
    EXPECT_LT(worst, 0.1) << "a voltage moved " << worst << " V in one cycle";
    EXPECT_EQ(core_->counters().plugin_errors, 0u);
    for (int i = 0; i < 120; ++i) step();  // the watched window closes
    flight::daemon::SwapReport rep;
    bool final = false;
    while (core_->controller_switch().pop_report(rep)) {
      EXPECT_EQ(rep.result, flight::daemon::SwapResult::switched) << rep.reason;
      final = final || rep.final;
    }
    EXPECT_TRUE(final);
  }
}

// ABI 1.1 only appended: every 1.0 field sits where it was, and a 1.0 plugin loads and flies.
TEST(PluginAbi11, OnlyAppendsFields) {
  static_assert(FLIGHT_PLUGIN_ABI_MAJOR == 1 && FLIGHT_PLUGIN_ABI_MINOR == 1);
  static_assert(offsetof(flight_vehicle, layout) == offsetof(abi10_vehicle, layout));
  static_assert(offsetof(flight_vehicle, rotor_speed_max_radps) == offsetof(abi10_vehicle, rotor_speed_max_radps));
  static_assert(FLIGHT_VEHICLE_SIZE_1_0 <= sizeof(abi10_vehicle) && offsetof(flight_vehicle, vehicle_kind) >= FLIGHT_VEHICLE_SIZE_1_0);
  static_assert(offsetof(flight_plugin_input, ref_yaw_rad) == offsetof(abi10_input, ref_yaw_rad));
  static_assert(offsetof(flight_plugin_input, ref_acceleration_mps2) == offsetof(abi10_input, ref_acceleration_mps2));
  static_assert(FLIGHT_INPUT_SIZE_1_0 == sizeof(abi10_input));
  static_assert(offsetof(flight_plugin_input, ref_pitch_rad) == sizeof(abi10_input));
  static_assert(sizeof(flight_plugin_output) == sizeof(abi10_output));
  static_assert(sizeof(flight_plugin_entry_t) == sizeof(abi10_entry));  // the entry table did not grow
  flight_plugin_input in{};
  in.struct_size = FLIGHT_INPUT_SIZE_1_0;
  EXPECT_FALSE(FLIGHT_INPUT_HAS(&in, ref_pitch_rad));
  in.struct_size = sizeof(in);
  EXPECT_TRUE(FLIGHT_INPUT_HAS(&in, ref_pitch_rad));
}

TEST(PluginAbi11, AnAbi10PluginStillLoadsAndFlies) {
  std::string err;
  auto p = load(kAbi10, quad(), "", err);
  ASSERT_NE(p, nullptr) << err;
  EXPECT_EQ(p->entry().abi_minor, 0u);
  flight_plugin_input in{};
  in.struct_size = sizeof(in);
  in.flags = FLIGHT_INPUT_ARMED;
  in.attitude_q[0] = 1.0;
  flight_plugin_output out{};
  out.struct_size = sizeof(out);
  ASSERT_EQ(p->step(in, out), FLIGHT_PLUGIN_OK);
  ASSERT_EQ(out.count, 4u);
  EXPECT_NEAR(out.values[0], quad().mass_kg * quad().gravity_mps2, 1e-12);
  // And a multirotor controller still refuses to fly the helicopter.
  EXPECT_EQ(load(kAbi10, heli(), "", err), nullptr);
  EXPECT_TRUE(contains(err, "2-DOF helicopter"));
}

}  // namespace
