// Faults: the plugin loader (daemon/plugin_loader.cpp) against hostile and broken plugins. Each is
// refused before it can run, with a message that names the problem; the real pid_cascade loads.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include "config.hpp"
#include "fault_util.hpp"
#include "flight/model/vehicle_model.hpp"
#include "params_defaults.hpp"
#include "plugin_loader.hpp"

namespace fs = std::filesystem;
using flight::daemon::LoadedPlugin;
using flight::daemon::load_plugin;
using flight::daemon::PluginPolicy;
using flight::daemon::resolve_plugin_path;
using flight::daemon::to_abi;
using flight::faults::TempDir;
using flight::faults::contains;
using flight::faults::params_defaults_yaml;

namespace {

const std::string kFaultDir = FLIGHT_FAULT_PLUGIN_DIR;
const std::string kPidCascade = FLIGHT_PID_CASCADE_SO;
constexpr double kPeriod = 0.002;

std::string fault_plugin(const std::string& name) { return kFaultDir + "/" + name; }

flight_vehicle vehicle() { return to_abi(flight::model::VehicleModel{}); }

// Loads what must be refused; returns the message.
std::string refusal(const std::string& path, const PluginPolicy& policy = {}, const std::string& params = "") {
  std::string err;
  auto p = load_plugin(path, policy, vehicle(), params, kPeriod, err);
  EXPECT_EQ(p, nullptr) << path << " was loaded, but must be refused";
  EXPECT_FALSE(err.empty()) << path << ": refused without a message";
  return err;
}

std::unique_ptr<LoadedPlugin> load_ok(const std::string& path, const PluginPolicy& policy = {},
                                      const std::string& params = "") {
  std::string err;
  auto p = load_plugin(path, policy, vehicle(), params, kPeriod, err);
  EXPECT_NE(p, nullptr) << path << ": " << err;
  EXPECT_TRUE(p == nullptr || err.empty()) << "loaded, but with an error message: " << err;
  return p;
}

TEST(FaultPluginLoader, FaultPluginsWereBuilt) {
  for (const char* name : {"bad_abi.so", "no_entry.so", "create_fails.so", "incomplete.so", "nan_output.so", "throws.so"})
    EXPECT_TRUE(fs::is_regular_file(fault_plugin(name))) << fault_plugin(name);
  EXPECT_TRUE(fs::is_regular_file(kPidCascade)) << kPidCascade;
}

TEST(FaultPluginLoader, RefusesWrongAbiMajor) {
  const auto err = refusal(fault_plugin("bad_abi.so"));
  EXPECT_TRUE(contains(err, "ABI"));
  EXPECT_TRUE(contains(err, "99"));
}

TEST(FaultPluginLoader, RefusesLibraryWithoutEntrySymbol) {
  EXPECT_TRUE(contains(refusal(fault_plugin("no_entry.so")), "no flight_plugin_entry"));
}

TEST(FaultPluginLoader, ReportsWhyCreateFailed) {
  EXPECT_TRUE(contains(refusal(fault_plugin("create_fails.so")), "gain matrix is singular"));
}

TEST(FaultPluginLoader, RefusesIncompleteEntryTable) {
  EXPECT_TRUE(contains(refusal(fault_plugin("incomplete.so")), "incomplete"));
}

TEST(FaultPluginLoader, ConstructorExceptionBecomesTheMessage) {
  EXPECT_TRUE(contains(refusal(fault_plugin("throws.so")), "bad params"));
}

TEST(FaultPluginLoader, RefusesTextFileNamedSo) {
  TempDir dir;
  const auto path = dir.file("not_elf.so");
  flight::faults::write_file(path, "#!/bin/sh\necho this is not a plugin\n", 0644);
  const auto err = refusal(path);
  EXPECT_TRUE(contains(err, "not a shared library"));
}

TEST(FaultPluginLoader, RefusesEmptyFileNamedSo) {
  TempDir dir;
  const auto path = dir.file("empty.so");
  flight::faults::write_file(path, "", 0644);
  EXPECT_TRUE(contains(refusal(path), "not a shared library"));
}

TEST(FaultPluginLoader, RefusesGroupWritablePlugin) {
  TempDir dir;
  const auto path = dir.file("pid_cascade.so");
  ASSERT_TRUE(flight::faults::copy_with_mode(kPidCascade, path, 0664));
  EXPECT_TRUE(contains(refusal(path), "writable"));
}

TEST(FaultPluginLoader, RefusesWorldWritablePlugin) {
  TempDir dir;
  const auto path = dir.file("pid_cascade.so");
  ASSERT_TRUE(flight::faults::copy_with_mode(kPidCascade, path, 0646));
  EXPECT_TRUE(contains(refusal(path), "writable"));
}

TEST(FaultPluginLoader, ACleanCopyOfTheSamePluginLoads) {
  // The control for the two above: the copy itself is fine, only its mode was wrong.
  TempDir dir;
  const auto path = dir.file("pid_cascade.so");
  ASSERT_TRUE(flight::faults::copy_with_mode(kPidCascade, path, 0644));
  EXPECT_NE(load_ok(path), nullptr);
}

TEST(FaultPluginLoader, RefusesPluginOutsideTheAllowedDirectory) {
  TempDir allowed, elsewhere;
  const auto path = elsewhere.file("pid_cascade.so");
  ASSERT_TRUE(flight::faults::copy_with_mode(kPidCascade, path, 0644));
  PluginPolicy policy;
  policy.allowed_dir = allowed.path().string();
  EXPECT_TRUE(contains(refusal(path, policy), "outside the plugin directory"));
}

TEST(FaultPluginLoader, RefusesDirectoryWhoseNameOnlyStartsLikeTheAllowedOne) {
  // /tmp/x/plugins_evil/p.so is not inside /tmp/x/plugins.
  TempDir root;
  fs::create_directories(root.path() / "plugins");
  fs::create_directories(root.path() / "plugins_evil");
  const auto path = (root.path() / "plugins_evil" / "pid_cascade.so").string();
  ASSERT_TRUE(flight::faults::copy_with_mode(kPidCascade, path, 0644));
  PluginPolicy policy;
  policy.allowed_dir = (root.path() / "plugins").string();
  EXPECT_TRUE(contains(refusal(path, policy), "outside the plugin directory"));
}

TEST(FaultPluginLoader, RefusesSymlinkInAllowedDirectoryPointingOutside) {
  TempDir allowed, elsewhere;
  const auto target = elsewhere.file("pid_cascade.so");
  ASSERT_TRUE(flight::faults::copy_with_mode(kPidCascade, target, 0644));
  const auto link = allowed.file("pid_cascade.so");
  fs::create_symlink(target, link);
  PluginPolicy policy;
  policy.allowed_dir = allowed.path().string();
  EXPECT_TRUE(contains(refusal(link, policy), "outside the plugin directory"));
}

TEST(FaultPluginLoader, RefusesDotDotEscapeFromAllowedDirectory) {
  TempDir root;
  fs::create_directories(root.path() / "plugins");
  const auto real = root.file("pid_cascade.so");
  ASSERT_TRUE(flight::faults::copy_with_mode(kPidCascade, real, 0644));
  PluginPolicy policy;
  policy.allowed_dir = (root.path() / "plugins").string();
  const auto sneaky = (root.path() / "plugins" / ".." / "pid_cascade.so").string();
  EXPECT_TRUE(contains(refusal(sneaky, policy), "outside the plugin directory"));
}

TEST(FaultPluginLoader, RefusesMissingFile) {
  TempDir dir;
  const auto path = dir.file("no_such_plugin.so");
  const auto err = refusal(path);
  EXPECT_TRUE(contains(err, "does not exist"));
  EXPECT_TRUE(contains(err, "no_such_plugin.so"));
}

TEST(FaultPluginLoader, RefusesDanglingSymlink) {
  TempDir dir;
  const auto link = dir.file("dangling.so");
  fs::create_symlink(dir.file("gone.so"), link);
  EXPECT_TRUE(contains(refusal(link), "dangling"));
}

TEST(FaultPluginLoader, RefusesADirectory) {
  TempDir dir;
  fs::create_directories(dir.path() / "dir.so");
  EXPECT_TRUE(contains(refusal(dir.file("dir.so")), "not a regular file"));
}

TEST(FaultPluginLoader, LoadsPidCascadeFromItsDirectory) {
  PluginPolicy policy;
  policy.allowed_dir = fs::path(kPidCascade).parent_path().string();
  auto p = load_ok(kPidCascade, policy);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->name(), "pid_cascade");
  EXPECT_EQ(p->entry().abi_major, static_cast<uint32_t>(FLIGHT_PLUGIN_ABI_MAJOR));
  EXPECT_EQ(p->entry().output_kind, FLIGHT_OUTPUT_THRUST_TORQUE);
  EXPECT_NE(p->instance(), nullptr);

  // One step at hover: a usable, finite wrench close to m g.
  flight_plugin_input in{};
  in.struct_size = sizeof(in);
  in.flags = FLIGHT_INPUT_ARMED;
  in.dt_s = kPeriod;
  in.attitude_q[0] = 1.0;
  in.position_m[2] = in.ref_position_m[2] = 1.0;
  flight_plugin_output out{};
  out.struct_size = sizeof(out);
  EXPECT_NE(p->step(in, out), FLIGHT_PLUGIN_ERROR);
  ASSERT_EQ(out.count, 4u);
  for (uint32_t i = 0; i < out.count; ++i) EXPECT_TRUE(std::isfinite(out.values[i])) << i;
  const flight::model::VehicleModel m;
  EXPECT_NEAR(out.values[0], m.mass_kg * m.gravity_mps2, 0.2 * m.mass_kg * m.gravity_mps2);
}

TEST(FaultPluginLoader, PidCascadeRefusesParamsOfTheWrongType) {
  for (const std::string params : {"max_tilt_rad: steep", "max_speed_mps: [1, 2]", "position: {kp: fast}"}) {
    SCOPED_TRACE(params);
    const auto err = refusal(kPidCascade, {}, params);
    EXPECT_TRUE(contains(err, "wrong type"));
    EXPECT_TRUE(contains(err, "pid_cascade"));
  }
  EXPECT_TRUE(contains(refusal(kPidCascade, {}, "max_tilt_rad: steep"), "max_tilt_rad"));
}

TEST(FaultPluginLoader, PidCascadeRefusesParamsThatAreNotAMapping) {
  EXPECT_TRUE(contains(refusal(kPidCascade, {}, "- 1\n- 2\n"), "mapping"));
}

TEST(FaultPluginLoader, PidCascadeRefusesMalformedYamlParams) {
  const auto err = refusal(kPidCascade, {}, "max_tilt_rad: [0.3,\n");
  EXPECT_TRUE(contains(err, "pid_cascade"));
}

TEST(FaultPluginLoader, PidCascadeRefusesOutOfRangeParams) {
  EXPECT_TRUE(contains(refusal(kPidCascade, {}, "max_tilt_rad: -0.3"), "max_tilt_rad"));
  EXPECT_TRUE(contains(refusal(kPidCascade, {}, "max_tilt_rad: .nan"), "max_tilt_rad"));
}

TEST(FaultPluginLoader, PidCascadeDesignsItsSpeedLoopFromIdentifiedTransferFunctions) {
  // Seed 000 eq. 11-16: `identified: {}` takes the paper's C(s) and STF(s); unusable ones, or
  // both kcr and identified, are refused with the reason.
  std::string err;
  auto ok = load_plugin(kPidCascade, {}, vehicle(), "speed: {identified: {}}", 0.002, err);
  EXPECT_NE(ok, nullptr) << err;
  EXPECT_TRUE(contains(refusal(kPidCascade, {}, "speed: {identified: {stf_gain: -2}}"), "speed.identified.stf_gain"));
  EXPECT_TRUE(contains(refusal(kPidCascade, {}, "speed: {identified: {}, kcr: 0.4, tcr: 2.5}"), "either"));
}

TEST(FaultPluginLoader, PidCascadeRefusesNonPositivePeriod) {
  std::string err;
  auto p = load_plugin(kPidCascade, {}, vehicle(), "", 0.0, err);
  EXPECT_EQ(p, nullptr);
  EXPECT_TRUE(contains(err, "period"));
}

TEST(FaultPluginLoader, RefusalLeavesTheLoaderUsable) {
  // A refused plugin must not leave state behind that spoils the next load.
  for (const char* bad : {"bad_abi.so", "no_entry.so", "create_fails.so", "incomplete.so", "throws.so"})
    (void)refusal(fault_plugin(bad));
  EXPECT_NE(load_ok(kPidCascade), nullptr);
  EXPECT_NE(load_ok(kPidCascade), nullptr);  // and twice
}

TEST(FaultPluginLoader, ResolvesNamesInThePluginDirectory) {
  const std::string dir = "/usr/lib/flight/plugins";
  EXPECT_EQ(resolve_plugin_path("pid_cascade", dir), dir + "/pid_cascade.so");
  EXPECT_EQ(resolve_plugin_path("pid_cascade", dir + "/"), dir + "/pid_cascade.so");
  // Paths are taken as given (the directory check still applies when loading).
  EXPECT_EQ(resolve_plugin_path("/opt/x/pid_cascade.so", dir), "/opt/x/pid_cascade.so");
  EXPECT_EQ(resolve_plugin_path("./pid_cascade.so", dir), "./pid_cascade.so");
}

}  // namespace

// Issue 19: params are checked against the plugin's embedded params.yaml before create() runs.
TEST(FaultPluginLoader, PidCascadeRefusesAGainOutsideItsDocumentedRange) {
  const auto err = refusal(kPidCascade, {}, "rate: {kp: 1e6}");
  EXPECT_TRUE(contains(err, "pid_cascade"));
  EXPECT_TRUE(contains(err, "rate.kp = 1e+06 is outside [0.1, 200] 1/s"));
}

TEST(FaultPluginLoader, PidCascadeRefusesUnknownKeysWithAHint) {
  EXPECT_TRUE(contains(refusal(kPidCascade, {}, "position: {kpp: 0.9}"), "unknown key position.kpp (did you mean position.kp?)"));
  EXPECT_TRUE(contains(refusal(kPidCascade, {}, "posiiton: {kp: 0.9}"), "did you mean position?"));
}

TEST(FaultPluginLoader, PidCascadeRefusesAFileThatIsNotParams) {
  const auto err = refusal(kPidCascade, {}, "root:$6$salt$hash:19700:0:99999:7:::\nbin:*:19700:0:99999:7:::\n");
  EXPECT_TRUE(contains(err, "is not a parameter name"));
  EXPECT_FALSE(contains(err, "root")) << "the text itself must not be echoed";
  EXPECT_TRUE(contains(refusal(kPidCascade, {}, "Lorem ipsum dolor sit amet"), "params must be a mapping"));
}

TEST(FaultPluginLoader, PidCascadeAcceptsTheDeployConfigsParams) {
  flight::daemon::DaemonConfig cfg;
  ASSERT_EQ(flight::daemon::load_config(FLIGHT_SOURCE_DIR "/deploy/config/flightd.yaml", cfg), "");
  ASSERT_EQ(cfg.plugin, "pid_cascade");
  EXPECT_NE(load_ok(kPidCascade, {}, cfg.plugin_params_yaml), nullptr) << cfg.plugin_params_yaml;
  EXPECT_NE(load_ok(kPidCascade, {}, "rate: {kp: 25}\nposition: {ti_s: .inf}"), nullptr);
}

// The documented defaults, all written out, must be what create() accepts: params.yaml and the
// plugin's code agree.
TEST(FaultPluginLoader, EveryPluginIsCreatedFromTheDefaultsItsParamsYamlDocuments) {
  flight::model::VehicleModel heli;
  ASSERT_EQ(flight::model::load_any_vehicle_model(FLIGHT_SOURCE_DIR "/deploy/models/heli2dof.yaml", heli), "");
  for (const char* name : {"pid_cascade", "lqr", "state_feedback_observer", "lpf_pid", "heli2dof_lpf_pid"}) {
    SCOPED_TRACE(name);
    int leaves = 0;
    const std::string params = params_defaults_yaml(std::string(FLIGHT_SOURCE_DIR "/plugins/") + name + "/params.yaml", leaves);
    ASSERT_GT(leaves, 5);
    const bool is_heli = std::string(name) == "heli2dof_lpf_pid";
    std::string err;
    auto p = load_plugin(std::string(FLIGHT_PLUGIN_BUILD_DIR "/") + name + ".so", {},
                         to_abi(is_heli ? heli : flight::model::VehicleModel{}), params, kPeriod, err);
    EXPECT_NE(p, nullptr) << err << "\n" << params;
  }
}

TEST(FaultPluginLoader, EveryPluginExportsItsParamsYamlAsItsSchema) {
  for (const char* name : {"pid_cascade", "lqr", "state_feedback_observer", "lpf_pid", "heli2dof_lpf_pid"}) {
    SCOPED_TRACE(name);
    void* h = dlopen((std::string(FLIGHT_PLUGIN_BUILD_DIR "/") + name + ".so").c_str(), RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(h, nullptr) << dlerror();
    const auto schema = reinterpret_cast<flight_plugin_params_schema_fn>(dlsym(h, FLIGHT_PLUGIN_PARAMS_SCHEMA_SYMBOL));
    ASSERT_NE(schema, nullptr);
    std::ifstream f(std::string(FLIGHT_SOURCE_DIR "/plugins/") + name + "/params.yaml");
    const std::string yaml((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    EXPECT_GT(yaml.size(), 1000u);
    EXPECT_EQ(std::string(schema()), yaml);
    dlclose(h);
  }
}

TEST(FaultPluginLoader, PluginWithoutASchemaLoadsOnlyWithEmptyParams) {
  const std::string abi10 = fault_plugin("abi_1_0.so");
  EXPECT_NE(load_ok(abi10), nullptr);
  EXPECT_NE(load_ok(abi10, {}, "{}"), nullptr);
  EXPECT_TRUE(contains(refusal(abi10, {}, "position: {kp: 1}"), "exports no flight_plugin_params_schema"));
}

TEST(FaultPluginLoader, HandWrittenSchemaOfACPluginIsChecked) {
  EXPECT_NE(load_ok(fault_plugin("nan_output.so"), {}, "short_count: true"), nullptr);
  EXPECT_TRUE(contains(refusal(fault_plugin("nan_output.so"), {}, "short_count: maybe"), "short_count has the wrong value"));
}
