// Plugin params against the plugin's params.yaml (daemon/plugin_params_check.cpp): what issue 19
// found accepted (a misspelt key, rate.kp: 1e6, a file that is not params at all) is refused with
// the key named, and every configuration the repository ships still passes.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include "fault_util.hpp"
#include "params_defaults.hpp"
#include "plugin_params_check.hpp"

namespace fs = std::filesystem;
using flight::daemon::check_plugin_params;
using flight::daemon::plugin_params_empty;
using flight::faults::contains;
using flight::faults::params_defaults_yaml;

namespace {

const fs::path kSource = FLIGHT_SOURCE_DIR;

std::string read(const fs::path& p) {
  std::ifstream f(p);
  EXPECT_TRUE(f.good()) << p;
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string schema(const std::string& plugin) { return read(kSource / "plugins" / plugin / "params.yaml"); }

std::string pid(const std::string& params) { return check_plugin_params(schema("pid_cascade"), params); }

std::string emit(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

}  // namespace

TEST(PluginParamsCheck, EmptyParamsKeepEveryDefault) {
  for (const char* params : {"", "{}", "# nothing set\n", "\n"}) {
    EXPECT_EQ(pid(params), "") << params;
    EXPECT_TRUE(plugin_params_empty(params)) << params;
  }
  EXPECT_FALSE(plugin_params_empty("position: {kp: 1}"));
  EXPECT_FALSE(plugin_params_empty("just some text"));
  EXPECT_FALSE(plugin_params_empty("a: [1,"));
}

TEST(PluginParamsCheck, UnknownKeyIsNamedByItsFullPath) {
  const auto err = pid("speed: {identified: {stf_delay: 0.7, stf_gain: 11}}");
  EXPECT_TRUE(contains(err, "unknown key speed.identified.stf_delay")) << err;
  EXPECT_TRUE(contains(err, "did you mean speed.identified.stf_delay_s?")) << err;
}

TEST(PluginParamsCheck, MisspeltKeyGetsAHint) {
  auto err = pid("position: {kpp: 0.9}");
  EXPECT_TRUE(contains(err, "unknown key position.kpp (did you mean position.kp?)")) << err;
  err = pid("posiiton: {kp: 0.9}");  // two letters swapped: one edit
  EXPECT_TRUE(contains(err, "unknown key posiiton (did you mean position?)")) << err;
  err = pid("max_tilt: 0.3");
  EXPECT_TRUE(contains(err, "unknown key max_tilt")) << err;
}

TEST(PluginParamsCheck, KeyInTheWrongGroupPointsToWhereItBelongs) {
  const auto err = pid("kp_yaw: 3");
  EXPECT_TRUE(contains(err, "unknown key kp_yaw (did you mean one of attitude.kp_yaw, rate.kp_yaw?)")) << err;
  const auto err_nested = pid("speed: {max_speed_mps: 3}");
  EXPECT_TRUE(contains(err_nested, "unknown key speed.max_speed_mps (did you mean max_speed_mps?)")) << err_nested;
}

TEST(PluginParamsCheck, UnknownKeyWithNothingCloseListsWhatTheGroupTakes) {
  const auto err = pid("position: {gain: 1}");
  EXPECT_TRUE(contains(err, "unknown key position.gain (position takes kp, ti_s, td_s)")) << err;
  EXPECT_FALSE(contains(err, "did you mean")) << err;
}

TEST(PluginParamsCheck, NumberOutOfRangeNamesKeyValueAndRange) {
  // The gain that flew the vehicle to 1813 m.
  EXPECT_EQ(pid("rate: {kp: 1e6}"), "rate.kp = 1e+06 is outside [0.1, 200] 1/s");
  EXPECT_EQ(pid("max_tilt_rad: -0.3"), "max_tilt_rad = -0.3 is outside [0.05, 0.8] rad");
  EXPECT_TRUE(contains(pid("max_tilt_rad: .nan"), "max_tilt_rad = nan is outside")) << pid("max_tilt_rad: .nan");
  EXPECT_TRUE(contains(pid("speed: {identified: {stf_gain: -2}}"), "speed.identified.stf_gain = -2 is outside [0, inf]"));
  // The bounds themselves, and .inf where max is .inf.
  EXPECT_EQ(pid("rate: {kp: 0.1, kp_yaw: 200}"), "");
  EXPECT_EQ(pid("position: {ti_s: .inf}"), "");
  EXPECT_TRUE(contains(pid("position: {ti_s: 0.001}"), "position.ti_s = 0.001 is outside [0.01, inf] s"));
}

TEST(PluginParamsCheck, WrongTypeNamesTheKey) {
  EXPECT_EQ(pid("max_tilt_rad: steep"), "max_tilt_rad has the wrong type: wants a number in rad, got 'steep'");
  EXPECT_EQ(pid("position: {kp: [1, 2]}"), "position.kp has the wrong type: wants a number in 1/s, got a list");
  EXPECT_EQ(pid("rate: {kp: }"), "rate.kp has the wrong type: wants a number in 1/s, got nothing");
  EXPECT_TRUE(contains(pid("position: 0.9"), "position is a group (kp, ti_s, td_s): wants a mapping, got '0.9'"));
  const std::string sfo = schema("state_feedback_observer");
  EXPECT_EQ(check_plugin_params(sfo, "attitude: {poles: -6}"), "attitude.poles has the wrong type: wants a list, got '-6'");
}

TEST(PluginParamsCheck, AllowedValuesOnly) {
  EXPECT_EQ(pid("acceleration_feedforward: false"), "");
  EXPECT_EQ(pid("speed: {kcr: 0.4, tcr: 2.5, zn_type: pi}"), "");
  EXPECT_EQ(pid("speed: {zn_type: pd}"), "speed.zn_type has the wrong value 'pd': wants one of p, pi, pid");
  EXPECT_EQ(pid("acceleration_feedforward: 3"), "acceleration_feedforward has the wrong value '3': wants one of true, false");
  const std::string lpf = schema("lpf_pid");
  EXPECT_TRUE(contains(check_plugin_params(lpf, "handover_torque: blnd"), "handover_torque has the wrong value 'blnd'"));
  EXPECT_EQ(check_plugin_params(lpf, "handover_torque: integral"), "");
}

TEST(PluginParamsCheck, PolesAreNumbersOrPairs) {
  const std::string sfo = schema("state_feedback_observer");
  EXPECT_EQ(check_plugin_params(sfo, "attitude: {observer_poles: [[-20, 2], [-20, -2], -30]}"), "");
  EXPECT_EQ(check_plugin_params(sfo, "attitude: {observer_poles: [-20, fast, -30]}"),
            "attitude.observer_poles[1] has the wrong type: wants a number in rad/s, got 'fast'");
}

TEST(PluginParamsCheck, TextThatIsNotParamsIsRefusedWithoutBeingQuoted) {
  for (const std::string text : {"just some words", "- 1\n- 2\n", "42"}) {
    const auto err = pid(text);
    EXPECT_TRUE(contains(err, "params must be a mapping")) << text << " -> " << err;
  }
  // A line of /etc/shadow ends in ':', so YAML reads it as a key: refused, and never echoed.
  const auto err_shadow = pid("root:$6$Zq3kV1$Jm0aQ/secret:19700:0:99999:7:::\ndaemon:*:19700:0:99999:7:::\n");
  EXPECT_TRUE(contains(err_shadow, "is not a parameter name")) << err_shadow;
  EXPECT_FALSE(contains(err_shadow, "root")) << err_shadow;
  EXPECT_FALSE(contains(err_shadow, "secret")) << err_shadow;
  const auto err_deep = pid("position: {\"kp; rm -rf /\": 1}");
  EXPECT_TRUE(contains(err_deep, "a key in position is not a parameter name")) << err_deep;
  const auto err = pid("max_tilt_rad: [0.3,\n");
  EXPECT_TRUE(contains(err, "params are not valid YAML")) << err;
  EXPECT_TRUE(contains(err, "line")) << err;
}

TEST(PluginParamsCheck, KeyGivenTwiceIsRefused) {
  EXPECT_EQ(pid("rate: {kp: 20}\nrate: {kp: 1e6}\n"), "rate is given twice");
}

TEST(PluginParamsCheck, BrokenSchemaIsReported) {
  EXPECT_TRUE(contains(check_plugin_params("a: [1,", "a: 1"), "schema is not valid YAML"));
  EXPECT_TRUE(contains(check_plugin_params("a: {description: x, min: low}", "a: 1"), "schema is malformed"));
}

// The acceptance side: the documented defaults of every plugin, each as a full params file.
TEST(PluginParamsCheck, EveryPluginsDefaultsPass) {
  int plugins = 0;
  for (const auto& dir : fs::directory_iterator(kSource / "plugins")) {
    const fs::path file = dir.path() / "params.yaml";
    if (!fs::is_regular_file(file)) continue;
    SCOPED_TRACE(file.string());
    ++plugins;
    int leaves = 0;
    const std::string params = params_defaults_yaml(file.string(), leaves);
    EXPECT_GT(leaves, 5);
    EXPECT_EQ(check_plugin_params(read(file), params), "") << params;
  }
  EXPECT_GE(plugins, 5);
}

// A misspelt field in params.yaml itself (`mx: 10`) would leave a gain unbounded without a word.
TEST(PluginParamsCheck, EveryParamsYamlUsesOnlyTheLayoutsFields) {
  const std::set<std::string> fields = {"description", "unit", "min", "max", "default", "values"};
  std::function<void(const YAML::Node&, const std::string&, int&)> walk = [&](const YAML::Node& g, const std::string& at,
                                                                             int& leaves) {
    for (const auto& kv : g) {
      const std::string path = at + kv.first.Scalar();
      ASSERT_TRUE(kv.second.IsMap()) << path << " is neither a group nor a leaf";
      if (!kv.second["description"]) {
        walk(kv.second, path + ".", leaves);
        continue;
      }
      ++leaves;
      for (const auto& f : kv.second) EXPECT_TRUE(fields.count(f.first.Scalar())) << path << ": " << f.first.Scalar();
      EXPECT_TRUE(kv.second["default"]) << path << " has no default (write default: none)";
    }
  };
  for (const auto& dir : fs::directory_iterator(kSource / "plugins")) {
    const fs::path file = dir.path() / "params.yaml";
    if (!fs::is_regular_file(file)) continue;
    int leaves = 0;
    walk(YAML::LoadFile(file.string()), "", leaves);
    EXPECT_GT(leaves, 5) << file;
  }
}

// ... and every params file the repository ships: plugins/*/params/, the daemon configs' plugin
// params and the missions' swap_params.
TEST(PluginParamsCheck, EveryShippedParamsFilePasses) {
  int files = 0;
  for (const auto& dir : fs::directory_iterator(kSource / "plugins")) {
    if (!fs::is_directory(dir.path() / "params")) continue;
    for (const auto& f : fs::directory_iterator(dir.path() / "params")) {
      ++files;
      EXPECT_EQ(check_plugin_params(read(dir.path() / "params.yaml"), read(f.path())), "") << f.path();
    }
  }
  EXPECT_GE(files, 4);
  for (const char* config : {"deploy/config/flightd.yaml", "deploy/etc/flightd.yaml"}) {
    const YAML::Node p = YAML::LoadFile((kSource / config).string())["plugin"];
    ASSERT_TRUE(p && p["name"] && p["params"]) << config;
    EXPECT_EQ(check_plugin_params(schema(p["name"].as<std::string>()), emit(p["params"])), "") << config;
  }
  int swaps = 0;
  for (const auto& f : fs::directory_iterator(kSource / "deploy/missions")) {
    const YAML::Node m = YAML::LoadFile(f.path().string());
    for (const auto& item : m["items"] ? m["items"] : YAML::Node()) {
      if (!item["swap_params"]) continue;
      ++swaps;
      const fs::path params = f.path().parent_path() / item["swap_params"].as<std::string>();
      EXPECT_EQ(check_plugin_params(schema(item["swap"].as<std::string>()), read(params)), "") << params;
    }
  }
  EXPECT_GE(swaps, 1);
}
