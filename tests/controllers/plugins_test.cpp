// The lqr, state_feedback_observer and lpf_pid plugins through the C ABI: defaults create at the rates
// flightd accepts (10..2000 Hz, and seed 001's 35 ms), bad params fail create() with a reason,
// and at hover on the reference the output is the hover thrust and no torque.
#include <gtest/gtest.h>
#include <dlfcn.h>

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "flight/model/vehicle_model.hpp"
#include "flight/plugin_api.h"
#include "plugin_loader.hpp"

namespace {

struct Plugin {
  void* handle = nullptr;
  const flight_plugin_entry_t* entry = nullptr;
  explicit Plugin(const std::string& name) {
    handle = dlopen((std::string(FLIGHT_PLUGIN_BUILD_DIR) + "/" + name + ".so").c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle) entry = static_cast<const flight_plugin_entry_t*>(dlsym(handle, FLIGHT_PLUGIN_ENTRY_SYMBOL));
  }
  ~Plugin() {
    if (handle) dlclose(handle);
  }
  Plugin(const Plugin&) = delete;
  Plugin& operator=(const Plugin&) = delete;
};

// The default model with the idle speed of deploy/models/quadrotor.yaml, as flightd hands it over.
flight_vehicle vehicle() {
  flight::model::VehicleModel m;
  m.rotor_speed_min_radps = 100.0;
  return flight::daemon::to_abi(m);
}

flight_plugin_input hover_input(double dt) {
  flight_plugin_input in{};
  in.struct_size = sizeof(in);
  in.flags = FLIGHT_INPUT_ARMED;
  in.dt_s = dt;
  in.position_m[2] = in.ref_position_m[2] = 1.0;
  in.attitude_q[0] = 1.0;
  return in;
}

class Plugins : public ::testing::TestWithParam<const char*> {};

}  // namespace

TEST_P(Plugins, LoadsWithTheCurrentAbi) {
  Plugin p(GetParam());
  ASSERT_NE(p.entry, nullptr) << dlerror();
  EXPECT_EQ(p.entry->abi_major, FLIGHT_PLUGIN_ABI_MAJOR);
  EXPECT_STREQ(p.entry->name, GetParam());
  EXPECT_EQ(p.entry->output_kind, FLIGHT_OUTPUT_THRUST_TORQUE);
}

TEST_P(Plugins, HoverOnTheReferenceGivesHoverThrustAndNoTorque) {
  Plugin p(GetParam());
  ASSERT_NE(p.entry, nullptr);
  const flight_vehicle v = vehicle();
  for (double rate : {10.0, 28.57, 500.0, 2000.0}) {
    char err[256] = "";
    flight_plugin_instance* inst = p.entry->create(&v, "", 1.0 / rate, err, sizeof err);
    ASSERT_NE(inst, nullptr) << err << " at " << rate << " Hz";
    const flight_plugin_input in = hover_input(1.0 / rate);
    flight_plugin_output out{};
    out.struct_size = sizeof(out);
    for (int k = 0; k < 50; ++k) ASSERT_EQ(p.entry->step(inst, &in, &out), FLIGHT_PLUGIN_OK);
    ASSERT_EQ(out.count, 4u);
    EXPECT_NEAR(out.values[0], v.mass_kg * v.gravity_mps2, 1e-6) << rate;
    for (int i = 1; i < 4; ++i) EXPECT_NEAR(out.values[i], 0.0, 1e-9) << rate;
    p.entry->destroy(inst);
  }
}

TEST_P(Plugins, PushesBackTowardTheReference) {
  // 10 cm east of the reference, level: the first response is a tilt toward -x, i.e. a negative
  // pitch torque (FLU: positive pitch tilts the thrust toward +x).
  Plugin p(GetParam());
  ASSERT_NE(p.entry, nullptr);
  const flight_vehicle v = vehicle();
  char err[256] = "";
  flight_plugin_instance* inst = p.entry->create(&v, "", 0.002, err, sizeof err);
  ASSERT_NE(inst, nullptr) << err;
  flight_plugin_input in = hover_input(0.002);
  in.position_m[0] = 0.1;
  in.position_m[1] = -0.1;  // and 10 cm south: a roll that tilts toward +y, i.e. negative roll
  flight_plugin_output out{};
  out.struct_size = sizeof(out);
  p.entry->step(inst, &in, &out);
  EXPECT_LT(out.values[2], 0.0);
  EXPECT_LT(out.values[1], 0.0);
  in.position_m[0] = in.position_m[1] = 0.0;
  in.position_m[2] = 0.9;  // 10 cm low: more thrust
  p.entry->reset(inst);
  p.entry->step(inst, &in, &out);
  EXPECT_GT(out.values[0], v.mass_kg * v.gravity_mps2);
  p.entry->destroy(inst);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Plugins, ::testing::Values("lqr", "state_feedback_observer", "lpf_pid"));

TEST(PluginParams, BadParamsFailCreateWithAReason) {
  const flight_vehicle v = vehicle();
  struct Case {
    const char* plugin;
    const char* params;
    const char* says;
  };
  const Case cases[] = {
      {"lqr", "max: {position_m: -1}", "position_m"},
      {"lqr", "weight: {angle: nope}", "angle"},
      {"lqr", "weight: {position: 0, altitude: 0, angle: 0, yaw: 0}", "LQR design failed"},
      {"state_feedback_observer", "attitude: {poles: [1, 2, 3, 4, 5, 6, 7, 8, 9]}", "left half plane"},
      {"state_feedback_observer", "attitude: {poles: [-1, -2]}", "9 poles"},
      {"state_feedback_observer", "position: {c_xdot: 0.1}", "wrong sign"},
      {"state_feedback_observer", "attitude: {observer_poles: [[-20, 5], -25, -30]}", "conjugate"},
      {"lpf_pid", "attitude: {kd: 1, n_s: 0}", "filter time constant"},
      {"lpf_pid", "altitude: {kp: -1}", "altitude"},
      {"lpf_pid", "yaw: {tf_s: -0.1}", "tf_s"},
      {"lpf_pid", "speed: {ti_s: 0}", "speed"},
      {"lpf_pid", "max_tilt_rad: 0", "max_tilt_rad"},
  };
  for (const auto& c : cases) {
    Plugin p(c.plugin);
    ASSERT_NE(p.entry, nullptr);
    char err[256] = "";
    flight_plugin_instance* inst = p.entry->create(&v, c.params, 0.002, err, sizeof err);
    EXPECT_EQ(inst, nullptr) << c.plugin << ": " << c.params;
    if (inst) p.entry->destroy(inst);
    EXPECT_NE(std::string(err).find(c.says), std::string::npos) << c.params << " -> " << err;
  }
}

TEST(PluginParams, ComplexPolesAndMeasuredRatesAreAccepted) {
  Plugin p("state_feedback_observer");
  ASSERT_NE(p.entry, nullptr);
  const flight_vehicle v = vehicle();
  char err[256] = "";
  flight_plugin_instance* inst = p.entry->create(
      &v, "attitude: {observer_poles: [[-20, 5], [-20, -5], -30], use_measured_rates: true}", 0.035, err, sizeof err);
  ASSERT_NE(inst, nullptr) << err;
  p.entry->destroy(inst);
  Plugin l("lqr");
  inst = l.entry->create(&v, "integral: {enabled: true}\nweight: {velocity: 0.5}", 0.002, err, sizeof err);
  ASSERT_NE(inst, nullptr) << err;
  l.entry->destroy(inst);
}

TEST(PluginHandover, TheNextStepContinuesTheAppliedOutput) {
  // Bumpless transfer: after handover(in, applied) the first step() returns about `applied`.
  const flight_vehicle v = vehicle();
  struct Case {
    const char* plugin;
    const char* params;
    bool torques;  // the plugin can take over the torques too, not only the thrust
  };
  // handover_torque: integral makes the torques exact too; the default (blend) leaves them to
  // flightd's fade, see BlendLeavesTheTorquesToTheHost.
  for (const Case& c : {Case{"state_feedback_observer", "attitude: {handover_torque: integral}", true},
                        Case{"state_feedback_observer", "attitude: {use_measured_rates: true, handover_torque: integral}", true},
                        Case{"state_feedback_observer", "", false},
                        Case{"lqr", "integral: {enabled: true}", false},
                        Case{"lpf_pid", "handover_torque: integral", true},
                        Case{"lpf_pid", "", false}}) {
    Plugin p(c.plugin);
    ASSERT_NE(p.entry, nullptr);
    char err[256] = "";
    flight_plugin_instance* inst = p.entry->create(&v, c.params, 0.002, err, sizeof err);
    ASSERT_NE(inst, nullptr) << err;
    flight_plugin_input in = hover_input(0.002);
    in.position_m[2] = 0.98;
    in.attitude_q[0] = std::cos(0.01);
    in.attitude_q[1] = std::sin(0.01);  // rolled 0.02 rad
    flight_plugin_output applied{};
    applied.struct_size = sizeof(applied);
    applied.count = 4;
    applied.values[0] = 0.9 * v.mass_kg * v.gravity_mps2;
    applied.values[1] = 0.01;
    applied.values[2] = -0.02;
    applied.values[3] = 0.003;
    ASSERT_EQ(p.entry->handover(inst, &in, &applied), FLIGHT_PLUGIN_OK);
    flight_plugin_output out{};
    out.struct_size = sizeof(out);
    p.entry->step(inst, &in, &out);
    EXPECT_NEAR(out.values[0], applied.values[0], 0.02 * applied.values[0]) << c.plugin << " " << c.params;
    if (c.torques) {
      for (int i = 1; i < 4; ++i) EXPECT_NEAR(out.values[i], applied.values[i], 2e-3) << c.plugin << " " << i;
    }
    p.entry->destroy(inst);
  }
}

TEST(PluginHandover, LpfPidContinuesExactlyWhileMoving) {
  // Tilted, turning, climbing and drifting, off the reference: the first output after handover
  // is the applied one (every axis has an integral to take the difference), and the next ones
  // move on from it smoothly rather than jumping to where the new law would have been.
  Plugin p("lpf_pid");
  ASSERT_NE(p.entry, nullptr);
  const flight_vehicle v = vehicle();
  char err[256] = "";
  flight_plugin_instance* inst = p.entry->create(&v, "handover_torque: integral", 0.002, err, sizeof err);
  ASSERT_NE(inst, nullptr) << err;
  flight_plugin_input in = hover_input(0.002);
  in.position_m[0] = 0.3;
  in.position_m[2] = 0.95;
  in.velocity_mps[0] = 0.4;
  in.velocity_mps[2] = 0.2;
  const Eigen::Quaterniond q = Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.08, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitX());
  in.attitude_q[0] = q.w();
  in.attitude_q[1] = q.x();
  in.attitude_q[2] = q.y();
  in.attitude_q[3] = q.z();
  in.angular_velocity_radps[0] = 0.3;
  in.angular_velocity_radps[1] = -0.2;
  in.angular_velocity_radps[2] = 0.5;
  in.ref_yaw_rad = -3.0;  // across +-pi from the heading: the short way round
  flight_plugin_output applied{};
  applied.struct_size = sizeof(applied);
  applied.count = 4;
  applied.values[0] = 1.05 * v.mass_kg * v.gravity_mps2;
  applied.values[1] = 0.02;
  applied.values[2] = -0.03;
  applied.values[3] = 0.004;
  ASSERT_EQ(p.entry->handover(inst, &in, &applied), FLIGHT_PLUGIN_OK);
  flight_plugin_output out{};
  out.struct_size = sizeof(out);
  ASSERT_EQ(p.entry->step(inst, &in, &out), FLIGHT_PLUGIN_OK);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.values[i], applied.values[i], 1e-9) << i;
  // One period later, the state moved on by its rates: a small change, not a jump.
  flight_plugin_output prev = out;
  in.position_m[0] += in.velocity_mps[0] * 0.002;
  in.position_m[2] += in.velocity_mps[2] * 0.002;
  ASSERT_EQ(p.entry->step(inst, &in, &out), FLIGHT_PLUGIN_OK);
  EXPECT_NEAR(out.values[0], prev.values[0], 0.01 * applied.values[0]);
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(out.values[i], prev.values[i], 0.01) << i;
  p.entry->destroy(inst);
}

TEST(PluginHandover, BlendLeavesTheTorquesToTheHost) {
  // By default the attitude integrators start empty at a swap: the first torques do not depend
  // on the torques applied before (flightd fades that difference out), while the thrust, a trim,
  // still continues the applied one.
  const flight_vehicle v = vehicle();
  for (const char* name : {"state_feedback_observer", "lpf_pid"}) {
    Plugin p(name);
    ASSERT_NE(p.entry, nullptr);
    char err[256] = "";
    auto first_output = [&](double torque_scale) {
      flight_plugin_instance* inst = p.entry->create(&v, "", 0.002, err, sizeof err);
      EXPECT_NE(inst, nullptr) << err;
      flight_plugin_input in = hover_input(0.002);
      in.attitude_q[0] = std::cos(0.01);
      in.attitude_q[1] = std::sin(0.01);
      flight_plugin_output applied{};
      applied.struct_size = sizeof(applied);
      applied.count = 4;
      applied.values[0] = 0.95 * v.mass_kg * v.gravity_mps2;
      for (int i = 1; i < 4; ++i) applied.values[i] = torque_scale * 0.01 * i;
      EXPECT_EQ(p.entry->handover(inst, &in, &applied), FLIGHT_PLUGIN_OK);
      flight_plugin_output out{};
      out.struct_size = sizeof(out);
      p.entry->step(inst, &in, &out);
      p.entry->destroy(inst);
      EXPECT_NEAR(out.values[0], applied.values[0], 0.02 * applied.values[0]) << name;
      return out;
    };
    const flight_plugin_output a = first_output(0.0), b = first_output(3.0);
    for (int i = 1; i < 4; ++i) EXPECT_NEAR(a.values[i], b.values[i], 1e-12) << name << " torque " << i;
  }
}
