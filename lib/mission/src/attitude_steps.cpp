#include "flight/mission/attitude_steps.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace flight::mission {

namespace {

std::string check_keys(const YAML::Node& n, const std::set<std::string>& allowed, const std::string& where) {
  for (const auto& kv : n) {
    const auto key = kv.first.as<std::string>();
    if (!allowed.count(key)) return where + "unknown key '" + key + "'";
  }
  return "";
}

bool finite_number(const YAML::Node& n, const char* key, double& out, std::string& err, const std::string& where) {
  if (!n[key]) return false;
  try {
    out = n[key].as<double>();
  } catch (const YAML::Exception&) {
    err = where + key + " must be a number";
    return false;
  }
  if (!std::isfinite(out)) err = where + key + " must be finite";
  return true;
}

}  // namespace

std::string AttitudeSteps::parse(const std::string& text, AttitudeSteps& out) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return std::string("not YAML: ") + e.what();
  }
  if (!n.IsMap()) return "a reference file is a mapping";
  if (auto e = check_keys(n, {"name", "kind", "duration_s", "steps", "disturbance"}, ""); !e.empty()) return e;
  AttitudeSteps r;
  std::string err;
  if (n["kind"] && n["kind"].as<std::string>() != "attitude_steps") return "kind must be attitude_steps";
  if (n["name"]) r.name_ = n["name"].as<std::string>();
  if (!n["steps"] || !n["steps"].IsSequence() || n["steps"].size() == 0) return "steps must be a non-empty list";
  AttitudeStep held;
  for (size_t i = 0; i < n["steps"].size(); ++i) {
    const YAML::Node s = n["steps"][i];
    const std::string where = "steps[" + std::to_string(i) + "]: ";
    if (!s.IsMap()) return where + "a step is a mapping";
    if (auto e = check_keys(s, {"t_s", "pitch_rad", "yaw_rad"}, where); !e.empty()) return e;
    AttitudeStep st = held;
    if (!finite_number(s, "t_s", st.t_s, err, where)) return err.empty() ? where + "t_s is required" : err;
    finite_number(s, "pitch_rad", st.pitch_rad, err, where);
    finite_number(s, "yaw_rad", st.yaw_rad, err, where);
    if (!err.empty()) return err;
    if (!r.steps_.empty() && !(st.t_s > r.steps_.back().t_s)) return where + "t_s must increase";
    r.steps_.push_back(st);
    held = st;
  }
  r.duration_s_ = r.steps_.back().t_s;
  if (finite_number(n, "duration_s", r.duration_s_, err, "") && r.duration_s_ < r.steps_.back().t_s)
    return "duration_s ends before the last step";
  if (!err.empty()) return err;
  if (n["disturbance"]) {
    if (!n["disturbance"].IsSequence()) return "disturbance must be a list of pulses";
    for (size_t i = 0; i < n["disturbance"].size(); ++i) {
      const YAML::Node d = n["disturbance"][i];
      const std::string where = "disturbance[" + std::to_string(i) + "]: ";
      if (!d.IsMap()) return where + "a pulse is a mapping";
      if (auto e = check_keys(d, {"axis", "start_s", "duration_s", "amplitude_nm"}, where); !e.empty()) return e;
      TorquePulse p;
      const std::string axis = d["axis"] ? d["axis"].as<std::string>() : "";
      if (axis == "pitch") p.axis = 0;
      else if (axis == "yaw") p.axis = 1;
      else return where + "axis must be pitch or yaw";
      if (!finite_number(d, "start_s", p.start_s, err, where) || !finite_number(d, "duration_s", p.duration_s, err, where) ||
          !finite_number(d, "amplitude_nm", p.amplitude_nm, err, where))
        return err.empty() ? where + "start_s, duration_s and amplitude_nm are required" : err;
      if (!(p.duration_s > 0.0)) return where + "duration_s must be positive";
      r.pulses_.push_back(p);
    }
  }
  out = std::move(r);
  return "";
}

std::string AttitudeSteps::load(const std::string& path, AttitudeSteps& out) {
  std::ifstream f(path);
  if (!f) return "cannot read reference file " + path;
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string err = parse(ss.str(), out);
  return err.empty() ? err : path + ": " + err;
}

AttitudeStep AttitudeSteps::at(double t) const {
  if (steps_.empty()) return {};
  AttitudeStep r = steps_.front();
  for (const auto& s : steps_) {
    if (s.t_s > t) break;
    r = s;
  }
  r.t_s = t;
  return r;
}

std::array<double, 2> AttitudeSteps::disturbance(double t) const {
  std::array<double, 2> d{0.0, 0.0};
  for (const auto& p : pulses_)
    if (t >= p.start_s && t < p.start_s + p.duration_s) d[static_cast<size_t>(p.axis)] += p.amplitude_nm;
  return d;
}

}  // namespace flight::mission
