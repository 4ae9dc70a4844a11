#include "config.hpp"

#include <sched.h>

#include <array>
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

namespace {

// A value of the wrong type, named by its key: yaml-cpp's own message gives a line and column only.
struct KeyError {
  std::string message;
};

const char* type_name(double*) { return "a number"; }
const char* type_name(int*) { return "an integer"; }
const char* type_name(bool*) { return "true or false"; }
const char* type_name(std::string*) { return "a string"; }

// Reads parent[key] into out when present; `where` is the section's dotted prefix ("failsafe.").
template <typename T>
void read(const YAML::Node& parent, const char* key, const std::string& where, T& out) {
  const YAML::Node n = parent[key];
  if (!n) return;
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "not a scalar");
    out = n.as<T>();
  } catch (const YAML::Exception&) {
    const std::string given = n.IsScalar() ? "'" + n.Scalar() + "'" : n.IsSequence() ? "a list" : "a mapping";
    throw KeyError{where + key + " must be " + type_name(static_cast<T*>(nullptr)) + ", not " + given};
  }
}

// A path when present, relative to the config file's directory (resolve).
void read_path(const YAML::Node& parent, const char* key, const std::string& where, const std::filesystem::path& base,
               std::string& out) {
  if (!parent[key]) return;
  read(parent, key, where, out);
  out = resolve(out, base);
}

// Refuses keys a section does not know: a typo must not silently fly the default.
void known_keys(const YAML::Node& section, const std::string& where, const std::set<std::string>& keys) {
  if (!section.IsMap()) throw KeyError{where.substr(0, where.size() - 1) + " must be a mapping"};
  for (const auto& kv : section)
    if (!keys.count(kv.first.as<std::string>())) throw KeyError{"unknown key '" + where + kv.first.as<std::string>() + "'"};
}

void read_pair(const YAML::Node& parent, const char* key, const std::string& where, std::array<double, 2>& out) {
  const YAML::Node n = parent[key];
  if (!n) return;
  if (!n.IsSequence() || n.size() != 2) throw KeyError{where + key + " must be a list of two numbers [x, y]"};
  for (size_t i = 0; i < 2; ++i) {
    double v = 0.0;
    YAML::Node holder;
    holder["v"] = n[i];
    read(holder, "v", where + key + "[" + std::to_string(i) + "]", v);
    out[i] = v;
  }
}

void read_envelope(const YAML::Node& e, SafetyEnvelope& env) {
  const std::string w = "envelope.";
  known_keys(e, w, {"shape", "center_m", "radius_m", "min_m", "max_m", "max_altitude_m", "max_tilt_deg", "max_speed_mps",
                    "max_rotor_spread", "rotor_spread_s", "max_output_ratio", "max_unreachable_cycles", "fallback_hold_s"});
  std::string shape = env.shape == FenceShape::box ? "box" : "cylinder";
  read(e, "shape", w, shape);
  if (shape == "box") env.shape = FenceShape::box;
  else if (shape == "cylinder") env.shape = FenceShape::cylinder;
  else throw KeyError{"envelope.shape must be cylinder or box, not '" + shape + "'"};
  read_pair(e, "center_m", w, env.center_m);
  read(e, "radius_m", w, env.radius_m);
  read_pair(e, "min_m", w, env.min_m);
  read_pair(e, "max_m", w, env.max_m);
  read(e, "max_altitude_m", w, env.max_altitude_m);
  double tilt_deg = env.max_tilt_rad * 180.0 / M_PI;
  read(e, "max_tilt_deg", w, tilt_deg);
  env.max_tilt_rad = tilt_deg * M_PI / 180.0;
  read(e, "max_speed_mps", w, env.max_speed_mps);
  read(e, "max_rotor_spread", w, env.max_rotor_spread);
  read(e, "rotor_spread_s", w, env.rotor_spread_s);
  read(e, "max_output_ratio", w, env.max_output_ratio);
  read(e, "max_unreachable_cycles", w, env.max_unreachable_cycles);
  read(e, "fallback_hold_s", w, env.fallback_hold_s);
}

}  // namespace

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
  const auto base = std::filesystem::absolute(path).parent_path();
  DaemonConfig c;
  try {
    known_keys(root, "", {"vehicle_model", "loop_rate_hz", "time_mode", "trigger", "rt", "plugin", "mission", "failsafe",
                          "status_rate_hz", "dds", "swap", "ground", "envelope", "watchdog", "resume"});
    read_path(root, "vehicle_model", "", base, c.vehicle_model);
    read(root, "loop_rate_hz", "", c.loop_rate_hz);
    read(root, "status_rate_hz", "", c.status_rate_hz);
    if (root["time_mode"]) {
      std::string m;
      read(root, "time_mode", "", m);
      if (m == "realtime") c.time_mode = TimeMode::realtime;
      else if (m == "lockstep") c.time_mode = TimeMode::lockstep;
      else return path + ": time_mode must be realtime or lockstep";
    }
    if (root["trigger"]) {
      std::string t;
      read(root, "trigger", "", t);
      if (!parse_trigger(t, c.trigger)) return path + ": trigger must be timer or estimate";
    }
    if (const auto rt = root["rt"]) {
      known_keys(rt, "rt.", {"priority", "dds_priority", "cpu", "lock_memory"});
      read(rt, "priority", "rt.", c.rt_priority);
      read(rt, "dds_priority", "rt.", c.dds_priority);
      read(rt, "cpu", "rt.", c.rt_cpu);
      read(rt, "lock_memory", "rt.", c.lock_memory);
    }
    if (const auto p = root["plugin"]) {
      known_keys(p, "plugin.", {"name", "path", "dir", "require_root_owned", "params"});
      read(p, "name", "plugin.", c.plugin);
      read_path(p, "path", "plugin.", base, c.plugin);
      read_path(p, "dir", "plugin.", base, c.plugin_dir);
      read(p, "require_root_owned", "plugin.", c.require_root_owned_plugins);
      if (p["params"]) {
        YAML::Emitter e;
        e << p["params"];
        c.plugin_params_yaml = e.c_str();
      }
    }
    if (const auto m = root["mission"]) {
      known_keys(m, "mission.", {"file", "autostart"});
      read_path(m, "file", "mission.", base, c.mission);
      read(m, "autostart", "mission.", c.autostart);
    }
    if (const auto f = root["failsafe"]) {
      const std::string w = "failsafe.";
      known_keys(f, w, {"estimate_timeout_s", "descent_s", "mocap_timeout_s", "mocap_hold_s", "setpoint_timeout_s",
                        "setpoint_land_after_s", "setpoint_loss"});
      read(f, "estimate_timeout_s", w, c.estimate_timeout_s);
      read(f, "descent_s", w, c.failsafe_descent_s);
      read(f, "mocap_timeout_s", w, c.mocap_timeout_s);
      read(f, "mocap_hold_s", w, c.mocap_hold_s);
      read(f, "setpoint_timeout_s", w, c.setpoint_timeout_s);
      read(f, "setpoint_land_after_s", w, c.setpoint_land_after_s);
      if (f["setpoint_loss"]) {
        std::string l;
        read(f, "setpoint_loss", w, l);
        if (!parse_setpoint_loss(l, c.setpoint_loss)) return path + ": failsafe.setpoint_loss must be hover or hold_last";
      }
    }
    if (const auto g = root["ground"]) {
      known_keys(g, "ground.", {"follow_after_mission"});
      read(g, "follow_after_mission", "ground.", c.follow_after_mission);
    }
    if (const auto d = root["dds"]) {
      known_keys(d, "dds.", {"domain_id"});
      read(d, "domain_id", "dds.", c.domain_id);
    }
    if (const auto w = root["swap"]) {
      const std::string s = "swap.";
      known_keys(w, s, {"shadow_s", "blend_s", "window_s", "max_error_growth_m", "step_budget", "vet_timeout_s"});
      read(w, "shadow_s", s, c.swap_shadow_s);
      read(w, "blend_s", s, c.swap_blend_s);
      read(w, "window_s", s, c.swap_window_s);
      read(w, "max_error_growth_m", s, c.swap_max_error_growth_m);
      read(w, "step_budget", s, c.swap_step_budget);
      read(w, "vet_timeout_s", s, c.swap_vet_timeout_s);
    }
    if (const auto e = root["envelope"]) read_envelope(e, c.envelope);
    if (const auto w = root["watchdog"]) {
      const std::string s = "watchdog.";
      known_keys(w, s, {"step_budget", "max_slow_steps", "max_overruns"});
      read(w, "step_budget", s, c.watchdog.step_budget);
      read(w, "max_slow_steps", s, c.watchdog.max_slow_steps);
      read(w, "max_overruns", s, c.watchdog.max_overruns);
    }
    if (const auto r = root["resume"]) {
      known_keys(r, "resume.", {"state_file", "max_age_s"});
      read_path(r, "state_file", "resume.", base, c.resume_file);
      read(r, "max_age_s", "resume.", c.resume_max_age_s);
    }
  } catch (const KeyError& e) {
    return path + ": " + e.message;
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
  if (c.dds_priority < 0 || c.dds_priority >= c.rt_priority)
    return "rt.dds_priority must be in [0, rt.priority): the control thread must stay above the threads that feed it";
  // Past a second, a frozen estimate is flown long enough to lose the vehicle (a 1e9 s timeout
  // kept a vehicle flying on an estimator that had died).
  if (!(c.estimate_timeout_s >= 0.005 && c.estimate_timeout_s <= 1.0)) return "failsafe.estimate_timeout_s must be in [0.005, 1]";
  if (!(c.failsafe_descent_s >= 0.0 && c.failsafe_descent_s <= 30.0)) return "failsafe.descent_s must be in [0, 30]";
  if (c.domain_id < 0 || c.domain_id > 232) return "dds.domain_id must be in [0, 232]";
  if (c.rt_cpu >= 0) {
    // A CPU that is not there, or that this process may not run on, must not become a warning
    // and an unpinned loop.
    cpu_set_t allowed;
    CPU_ZERO(&allowed);
    if (c.rt_cpu >= CPU_SETSIZE || sched_getaffinity(0, sizeof allowed, &allowed) != 0 || !CPU_ISSET(c.rt_cpu, &allowed))
      return "rt.cpu " + std::to_string(c.rt_cpu) + " is not a CPU this process may run on (-1: no pinning)";
  } else if (c.rt_cpu != -1) {
    return "rt.cpu must be a CPU number, or -1 for no pinning";
  }
  if (auto e = check_envelope(c.envelope); !e.empty()) return e;
  if (auto e = check_watchdog(c.watchdog, 1.0 / c.loop_rate_hz); !e.empty()) return e;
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
  // Longer, and a vehicle carried by hand minutes after a crash could spin up in the hand.
  if (!(c.resume_max_age_s > 0.0 && c.resume_max_age_s <= 60.0)) return "resume.max_age_s must be in (0, 60]";
  return {};
}

}  // namespace flight::daemon
