#include "config.hpp"

#include <cmath>
#include <filesystem>
#include <set>
#include <yaml-cpp/yaml.h>

namespace flight::daemon {

namespace {

// Relative paths in the file are relative to the file itself, so a config can travel with its
// model and plugins.
std::string resolve(const std::string& p, const std::filesystem::path& base) {
  if (p.empty() || std::filesystem::path(p).is_absolute()) return p;
  return (base / p).lexically_normal().string();
}

}  // namespace

bool parse_trigger(const std::string& s, LoopTrigger& out) {
  if (s == "timer") out = LoopTrigger::timer;
  else if (s == "estimate") out = LoopTrigger::estimate;
  else return false;
  return true;
}

const char* trigger_name(LoopTrigger t) { return t == LoopTrigger::estimate ? "estimate" : "timer"; }

bool parse_setpoint_loss(const std::string& s, SetpointLoss& out) {
  if (s == "hover") out = SetpointLoss::hover;
  else if (s == "hold_last") out = SetpointLoss::hold_last;
  else return false;
  return true;
}

std::string load_config(const std::string& path, DaemonConfig& out) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return "cannot read config '" + path + "'";
  } catch (const YAML::Exception& e) {
    return path + ": not valid YAML: " + e.what();
  } catch (const std::exception& e) {  // e.g. a directory: the stream fails with ios_failure
    return "cannot read config '" + path + "': " + e.what();
  }
  if (!root.IsMap()) return path + ": the config must be a YAML mapping";
  static const std::set<std::string> known = {"vehicle_model", "loop_rate_hz", "time_mode", "trigger", "rt", "plugin",
                                              "mission", "failsafe", "status_rate_hz", "dds", "swap", "ground"};
  for (const auto& kv : root)
    if (!known.count(kv.first.as<std::string>())) return path + ": unknown key '" + kv.first.as<std::string>() + "'";
  const auto base = std::filesystem::absolute(path).parent_path();
  DaemonConfig c;
  try {
    if (root["vehicle_model"]) c.vehicle_model = resolve(root["vehicle_model"].as<std::string>(), base);
    if (root["loop_rate_hz"]) c.loop_rate_hz = root["loop_rate_hz"].as<double>();
    if (root["status_rate_hz"]) c.status_rate_hz = root["status_rate_hz"].as<double>();
    if (root["time_mode"]) {
      const auto m = root["time_mode"].as<std::string>();
      if (m == "realtime") c.time_mode = TimeMode::realtime;
      else if (m == "lockstep") c.time_mode = TimeMode::lockstep;
      else return path + ": time_mode must be realtime or lockstep";
    }
    if (root["trigger"] && !parse_trigger(root["trigger"].as<std::string>(), c.trigger))
      return path + ": trigger must be timer or estimate";
    if (const auto rt = root["rt"]) {
      if (rt["priority"]) c.rt_priority = rt["priority"].as<int>();
      if (rt["cpu"]) c.rt_cpu = rt["cpu"].as<int>();
      if (rt["lock_memory"]) c.lock_memory = rt["lock_memory"].as<bool>();
    }
    if (const auto p = root["plugin"]) {
      if (p["name"]) c.plugin = p["name"].as<std::string>();
      if (p["path"]) c.plugin = resolve(p["path"].as<std::string>(), base);
      if (p["dir"]) c.plugin_dir = resolve(p["dir"].as<std::string>(), base);
      if (p["require_root_owned"]) c.require_root_owned_plugins = p["require_root_owned"].as<bool>();
      if (p["params"]) {
        YAML::Emitter e;
        e << p["params"];
        c.plugin_params_yaml = e.c_str();
      }
    }
    if (const auto m = root["mission"]) {
      if (m["file"]) c.mission = resolve(m["file"].as<std::string>(), base);
      if (m["autostart"]) c.autostart = m["autostart"].as<bool>();
    }
    if (const auto f = root["failsafe"]) {
      static const std::set<std::string> keys = {"estimate_timeout_s", "descent_s", "mocap_timeout_s", "mocap_hold_s",
                                                 "setpoint_timeout_s", "setpoint_land_after_s", "setpoint_loss"};
      for (const auto& kv : f)
        if (!keys.count(kv.first.as<std::string>())) return path + ": unknown key 'failsafe." + kv.first.as<std::string>() + "'";
      if (f["estimate_timeout_s"]) c.estimate_timeout_s = f["estimate_timeout_s"].as<double>();
      if (f["descent_s"]) c.failsafe_descent_s = f["descent_s"].as<double>();
      if (f["mocap_timeout_s"]) c.mocap_timeout_s = f["mocap_timeout_s"].as<double>();
      if (f["mocap_hold_s"]) c.mocap_hold_s = f["mocap_hold_s"].as<double>();
      if (f["setpoint_timeout_s"]) c.setpoint_timeout_s = f["setpoint_timeout_s"].as<double>();
      if (f["setpoint_land_after_s"]) c.setpoint_land_after_s = f["setpoint_land_after_s"].as<double>();
      if (f["setpoint_loss"]) {
        if (!parse_setpoint_loss(f["setpoint_loss"].as<std::string>(), c.setpoint_loss))
          return path + ": failsafe.setpoint_loss must be hover or hold_last";
      }
    }
    if (const auto g = root["ground"]) {
      for (const auto& kv : g)
        if (kv.first.as<std::string>() != "follow_after_mission") return path + ": unknown key 'ground." + kv.first.as<std::string>() + "'";
      if (g["follow_after_mission"]) c.follow_after_mission = g["follow_after_mission"].as<bool>();
    }
    if (const auto d = root["dds"]) {
      if (d["domain_id"]) c.domain_id = d["domain_id"].as<int>();
    }
    if (const auto w = root["swap"]) {
      static const std::set<std::string> swap_keys = {"shadow_s", "blend_s", "window_s", "max_error_growth_m",
                                                      "step_budget", "vet_timeout_s"};
      for (const auto& kv : w)
        if (!swap_keys.count(kv.first.as<std::string>())) return path + ": unknown key 'swap." + kv.first.as<std::string>() + "'";
      if (w["shadow_s"]) c.swap_shadow_s = w["shadow_s"].as<double>();
      if (w["blend_s"]) c.swap_blend_s = w["blend_s"].as<double>();
      if (w["window_s"]) c.swap_window_s = w["window_s"].as<double>();
      if (w["max_error_growth_m"]) c.swap_max_error_growth_m = w["max_error_growth_m"].as<double>();
      if (w["step_budget"]) c.swap_step_budget = w["step_budget"].as<double>();
      if (w["vet_timeout_s"]) c.swap_vet_timeout_s = w["vet_timeout_s"].as<double>();
    }
  } catch (const YAML::Exception& e) {
    return path + ": " + e.what();
  }
  out = c;
  return {};
}

std::string validate(const DaemonConfig& c) {
  if (c.vehicle_model.empty()) return "vehicle_model is not set";
  if (c.plugin.empty()) return "plugin.name or plugin.path is not set";
  if (!(c.loop_rate_hz >= 10.0 && c.loop_rate_hz <= 2000.0)) return "loop_rate_hz must be in [10, 2000]";
  if (!(c.status_rate_hz > 0.0 && c.status_rate_hz <= c.loop_rate_hz)) return "status_rate_hz must be in (0, loop_rate_hz]";
  if (c.rt_priority < 1 || c.rt_priority > 99) return "rt.priority must be in [1, 99]";
  if (!(c.estimate_timeout_s > 0.0 && std::isfinite(c.estimate_timeout_s))) return "failsafe.estimate_timeout_s must be positive";
  if (!(c.failsafe_descent_s >= 0.0 && std::isfinite(c.failsafe_descent_s))) return "failsafe.descent_s must be >= 0";
  if (c.autostart && c.mission.empty()) return "mission.autostart needs mission.file";
  if (!(c.mocap_timeout_s >= 0.0 && c.mocap_timeout_s <= 10.0)) return "failsafe.mocap_timeout_s must be in [0, 10]";
  if (!(c.mocap_hold_s >= 0.0 && c.mocap_hold_s <= 60.0)) return "failsafe.mocap_hold_s must be in [0, 60]";
  if (!(c.setpoint_timeout_s > 0.0 && c.setpoint_timeout_s <= 10.0)) return "failsafe.setpoint_timeout_s must be in (0, 10]";
  if (!(c.setpoint_land_after_s >= 0.0 && c.setpoint_land_after_s <= 600.0))
    return "failsafe.setpoint_land_after_s must be in [0, 600]";
  for (double v : {c.swap_shadow_s, c.swap_blend_s, c.swap_window_s})
    if (!(v >= 0.0 && v <= 60.0)) return "swap.shadow_s, blend_s and window_s must be in [0, 60]";
  if (!(c.swap_max_error_growth_m > 0.0 && std::isfinite(c.swap_max_error_growth_m))) return "swap.max_error_growth_m must be positive";
  if (!(c.swap_step_budget > 0.0 && c.swap_step_budget <= 1.0)) return "swap.step_budget must be in (0, 1]";
  if (!(c.swap_vet_timeout_s > 0.0 && c.swap_vet_timeout_s <= 60.0)) return "swap.vet_timeout_s must be in (0, 60]";
  return {};
}

}  // namespace flight::daemon
