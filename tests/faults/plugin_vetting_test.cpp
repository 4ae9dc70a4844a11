// Vetting out of process (daemon/plugin_vetting.hpp): a good controller passes with its step()
// time measured; a broken one is refused with the reason named, and flightd's process survives.
#include <gtest/gtest.h>

#include <chrono>

#include "fault_util.hpp"
#include "plugin_vetting.hpp"

using flight::daemon::VetRequest;
using flight::daemon::VetResult;
using flight::daemon::vet_in_child;
using flight::faults::contains;

namespace {
VetResult vet(const std::string& plugin, double timeout_s = 5.0) {
  VetRequest r;
  r.program = FLIGHT_PLUGIN_VET_BIN;
  r.plugin_path = plugin;
  r.model_path = FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml";
  r.timeout_s = timeout_s;
  r.step_budget_s = 0.01;
  return vet_in_child(r);
}
}  // namespace

TEST(PluginVetting, AGoodControllerPassesWithItsStepTimeMeasured) {
  const VetResult r = vet(FLIGHT_PID_CASCADE_SO);
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.steps, 300);
  EXPECT_GT(r.step_max_us, 0.0);
  EXPECT_LE(r.step_p99_us, r.step_max_us);
}

// nan_output speaks rotor speeds: flightd swaps only between thrust-torque controllers, and says so.
TEST(PluginVetting, AControllerOfAnotherOutputKindIsRefused) {
  const VetResult r = vet(FLIGHT_FAULT_PLUGIN_DIR "/nan_output.so");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.reason, "output kind"));
}

TEST(PluginVetting, WrongAbiIsRefused) {
  const VetResult r = vet(FLIGHT_FAULT_PLUGIN_DIR "/bad_abi.so");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.reason, "ABI"));
}

TEST(PluginVetting, ACreateThatFailsIsRefusedWithItsReason) {
  const VetResult r = vet(FLIGHT_FAULT_PLUGIN_DIR "/create_fails.so");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.reason, "vetting:"));
}

TEST(PluginVetting, AMissingVettingProgramIsAClearRefusal) {
  VetRequest req;
  req.program = "/nonexistent/flight-plugin-vet";
  req.plugin_path = FLIGHT_PID_CASCADE_SO;
  req.model_path = FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml";
  const VetResult r = vet_in_child(req);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.reason, "cannot start"));
}

// The hostile fixtures (plugins/misbehaves.c): each is refused in vetting, named by where it failed.
TEST(PluginVetting, ACrashInCreateIsRefused) {
  const VetResult r = vet(FLIGHT_FAULT_PLUGIN_DIR "/segv_create.so");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.reason, "crashed in create"));
  EXPECT_TRUE(contains(r.reason, "signal 11"));
}

TEST(PluginVetting, ACrashInTheHundredthStepIsRefused) {
  const VetResult r = vet(FLIGHT_FAULT_PLUGIN_DIR "/segv_step.so");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.reason, "crashed in step() call 101"));
}

TEST(PluginVetting, AStepThatNeverReturnsIsKilledAndRefused) {
  const auto t0 = std::chrono::steady_clock::now();
  const VetResult r = vet(FLIGHT_FAULT_PLUGIN_DIR "/hang.so", 1.0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.reason, "no answer within 1 s, stuck in step() call 26"));
  EXPECT_LT(took, 3.0);
}

TEST(PluginVetting, UnboundedAllocationIsRefused) {
  const VetResult r = vet(FLIGHT_FAULT_PLUGIN_DIR "/alloc_bomb.so");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.reason, "crashed in step()"));
}

// These two fly well for a while: vetting cannot see what they do later; the rollback does.
TEST(PluginVetting, LateFaultsPassVetting) {
  EXPECT_TRUE(vet(FLIGHT_FAULT_PLUGIN_DIR "/nan_later.so").ok);
  EXPECT_TRUE(vet(FLIGHT_FAULT_PLUGIN_DIR "/drift.so").ok);
}

// The 2-DOF helicopter: its motor-voltage plugin is vetted on its model (hovering at pitch 0 on
// the trim voltages when nothing has flown yet), a multirotor plugin refused for it.
TEST(PluginVetting, TheHelicoptersPluginPassesOnItsModelAndAMultirotorOneIsRefused) {
  VetRequest r;
  r.program = FLIGHT_PLUGIN_VET_BIN;
  r.plugin_path = FLIGHT_HELI_LPF_PID_SO;
  r.model_path = FLIGHT_SOURCE_DIR "/deploy/models/heli2dof.yaml";
  r.timeout_s = 5.0;
  r.step_budget_s = 0.01;
  const VetResult ok = vet_in_child(r);
  EXPECT_TRUE(ok.ok) << ok.reason;
  EXPECT_EQ(ok.steps, 300);
  r.plugin_path = FLIGHT_PID_CASCADE_SO;
  const VetResult refused = vet_in_child(r);
  EXPECT_FALSE(refused.ok);
  EXPECT_TRUE(contains(refused.reason, "2-DOF helicopter"));
}
