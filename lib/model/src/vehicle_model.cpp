#include "flight/model/vehicle_model.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>
#include <yaml-cpp/yaml.h>

namespace flight::model {

double VehicleModel::hover_rotor_speed() const {
  return std::sqrt(mass_kg * gravity_mps2 / (rotor_count * k_thrust));
}

Eigen::Matrix<double, 4, Eigen::Dynamic> VehicleModel::allocation() const {
  Eigen::Matrix<double, 4, Eigen::Dynamic> a(4, rotor_count);
  const double step = 2.0 * M_PI / rotor_count;
  // "x": rotor 1 front-right (-step/2), as the header documents; counting continues counter-clockwise.
  const double offset = layout == RotorLayout::plus ? 0.0 : -step / 2.0;
  for (int i = 0; i < rotor_count; ++i) {
    // Rotor i sits at angle offset + i*step (counter-clockwise from +x); even index spins so that
    // its reaction torque is +z (rotor 1 of seed 001).
    const double ang = offset + i * step;
    const double x = arm_length_m * std::cos(ang), y = arm_length_m * std::sin(ang);
    a(0, i) = k_thrust;
    a(1, i) = y * k_thrust;   // r x F, F along +z: tau_x = y F
    a(2, i) = -x * k_thrust;  // tau_y = -x F
    a(3, i) = (i % 2 == 0 ? 1.0 : -1.0) * k_drag;
  }
  // Clean round-off so that exact zeros of the "plus" layout stay exact.
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < rotor_count; ++c)
      if (std::abs(a(r, c)) < 1e-15 * k_thrust) a(r, c) = 0.0;
  return a;
}

namespace {

template <typename T>
bool read(const YAML::Node& n, const char* key, T& out, std::string& err) {
  if (!n[key]) return false;
  try {
    out = n[key].as<T>();
  } catch (const YAML::Exception& e) {
    err = std::string("key '") + key + "': " + e.what();
  }
  return true;
}

// One effect: a mapping of `enabled` and the effect's parameters, each an optional double.
struct EffectKeys {
  const char* name;
  bool* enabled;
  std::vector<std::pair<const char*, double*>> params;
  std::vector<std::pair<const char*, int*>> ints = {};  // whole-number parameters (an index, a seed)
};

std::vector<EffectKeys> effect_keys(ModelEffects& e) {
  return {
      {"rotor_drag", &e.rotor_drag.enabled,
       {{"dx_per_s", &e.rotor_drag.dx_per_s}, {"dy_per_s", &e.rotor_drag.dy_per_s}, {"dz_per_s", &e.rotor_drag.dz_per_s}}},
      {"motor_lag", &e.motor_lag.enabled, {{"tau_up_s", &e.motor_lag.tau_up_s}, {"tau_down_s", &e.motor_lag.tau_down_s}}},
      {"transport_delay", &e.transport_delay.enabled, {{"delay_s", &e.transport_delay.delay_s}}},
      {"thrust_scale", &e.thrust_scale.enabled, {{"scale", &e.thrust_scale.scale}}},
      {"mass_error", &e.mass_error.enabled, {{"payload_kg", &e.mass_error.payload_kg}}},
      {"ground_effect", &e.ground_effect.enabled, {{"rotor_radius_m", &e.ground_effect.rotor_radius_m}}},
      {"quadratic_drag", &e.quadratic_drag.enabled,
       {{"cd_area_x_m2", &e.quadratic_drag.cd_area_x_m2}, {"cd_area_y_m2", &e.quadratic_drag.cd_area_y_m2},
        {"cd_area_z_m2", &e.quadratic_drag.cd_area_z_m2}, {"air_density_kgpm3", &e.quadratic_drag.air_density_kgpm3}}},
      {"cog_offset", &e.cog_offset.enabled, {{"x_m", &e.cog_offset.x_m}, {"y_m", &e.cog_offset.y_m}}},
      {"battery_sag", &e.battery_sag.enabled,
       {{"loss_per_ah", &e.battery_sag.loss_per_ah}, {"pack_voltage_v", &e.battery_sag.pack_voltage_v},
        {"efficiency", &e.battery_sag.efficiency}}},
      {"rotor_gyro", &e.rotor_gyro.enabled, {{"rotor_inertia_kgm2", &e.rotor_gyro.rotor_inertia_kgm2}}},
      {"wind", &e.wind.enabled,
       {{"vx_mps", &e.wind.vx_mps}, {"vy_mps", &e.wind.vy_mps}, {"vz_mps", &e.wind.vz_mps},
        {"gust_mps", &e.wind.gust_mps}, {"gust_time_s", &e.wind.gust_time_s}},
       {{"seed", &e.wind.seed}}},
      {"weak_motor", &e.weak_motor.enabled, {{"gain", &e.weak_motor.gain}}, {{"motor", &e.weak_motor.motor}}},
  };
}

std::string parse_effects(const YAML::Node& n, ModelEffects& out) {
  if (!n.IsMap()) return "effects must be a mapping of effect names";
  ModelEffects e;
  auto keys = effect_keys(e);
  for (const auto& kv : n) {
    const auto name = kv.first.as<std::string>();
    const auto it = std::find_if(keys.begin(), keys.end(), [&](const EffectKeys& k) { return name == k.name; });
    if (it == keys.end()) return "unknown effect '" + name + "'";
    if (!kv.second.IsMap()) return "effects." + name + " must be a mapping";
    for (const auto& p : kv.second) {
      const auto key = p.first.as<std::string>();
      try {
        if (key == "enabled") {
          *it->enabled = p.second.as<bool>();
          continue;
        }
        const auto param = std::find_if(it->params.begin(), it->params.end(),
                                        [&](const auto& q) { return key == q.first; });
        const auto whole = std::find_if(it->ints.begin(), it->ints.end(),
                                        [&](const auto& q) { return key == q.first; });
        if (param != it->params.end()) *param->second = p.second.as<double>();
        else if (whole != it->ints.end()) *whole->second = p.second.as<int>();
        else return "effects." + name + ": unknown key '" + key + "'";
      } catch (const YAML::Exception& ex) {
        return "effects." + name + "." + key + ": " + ex.what();
      }
    }
  }
  out = e;
  return {};
}

}  // namespace

std::string validate_effects(const ModelEffects& e, double nominal_mass_kg, int rotor_count) {
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (e.rotor_drag.enabled && !(finite_nonneg(e.rotor_drag.dx_per_s) && finite_nonneg(e.rotor_drag.dy_per_s) &&
                                finite_nonneg(e.rotor_drag.dz_per_s)))
    return "effects.rotor_drag: dx_per_s, dy_per_s, dz_per_s must be >= 0";
  if (e.motor_lag.enabled && !(e.motor_lag.tau_up_s > 0.0 && e.motor_lag.tau_down_s > 0.0 &&
                               std::isfinite(e.motor_lag.tau_up_s) && std::isfinite(e.motor_lag.tau_down_s)))
    return "effects.motor_lag: tau_up_s and tau_down_s must be positive";
  if (e.transport_delay.enabled && !(finite_nonneg(e.transport_delay.delay_s) && e.transport_delay.delay_s <= 1.0))
    return "effects.transport_delay: delay_s must be in [0, 1] s";
  if (e.thrust_scale.enabled && !(e.thrust_scale.scale > 0.0 && std::isfinite(e.thrust_scale.scale)))
    return "effects.thrust_scale: scale must be positive";
  if (e.mass_error.enabled && !(std::isfinite(e.mass_error.payload_kg) && nominal_mass_kg + e.mass_error.payload_kg > 0.0))
    return "effects.mass_error: payload_kg must leave a positive mass";
  if (e.ground_effect.enabled && !(e.ground_effect.rotor_radius_m > 0.0 && std::isfinite(e.ground_effect.rotor_radius_m)))
    return "effects.ground_effect: rotor_radius_m must be positive";
  const auto& qd = e.quadratic_drag;
  if (qd.enabled && !(finite_nonneg(qd.cd_area_x_m2) && finite_nonneg(qd.cd_area_y_m2) && finite_nonneg(qd.cd_area_z_m2) &&
                      qd.air_density_kgpm3 > 0.0 && std::isfinite(qd.air_density_kgpm3)))
    return "effects.quadratic_drag: drag areas must be >= 0 and air_density_kgpm3 positive";
  if (e.cog_offset.enabled && !(std::isfinite(e.cog_offset.x_m) && std::isfinite(e.cog_offset.y_m)))
    return "effects.cog_offset: x_m and y_m must be finite";
  const auto& b = e.battery_sag;
  if (b.enabled && !(finite_nonneg(b.loss_per_ah) && b.pack_voltage_v > 0.0 && std::isfinite(b.pack_voltage_v) &&
                     b.efficiency > 0.0 && b.efficiency <= 1.0))
    return "effects.battery_sag: loss_per_ah >= 0, pack_voltage_v > 0 and efficiency in (0, 1]";
  if (e.rotor_gyro.enabled && !finite_nonneg(e.rotor_gyro.rotor_inertia_kgm2))
    return "effects.rotor_gyro: rotor_inertia_kgm2 must be >= 0";
  const auto& w = e.wind;
  if (w.enabled && !(std::isfinite(w.vx_mps) && std::isfinite(w.vy_mps) && std::isfinite(w.vz_mps) &&
                     finite_nonneg(w.gust_mps) && w.gust_time_s > 0.0 && std::isfinite(w.gust_time_s)))
    return "effects.wind: finite velocities, gust_mps >= 0 and gust_time_s > 0";
  // The plant has no other path by which moving air could push the vehicle.
  if (w.enabled && !e.rotor_drag.enabled && !e.quadratic_drag.enabled)
    return "effects.wind acts through drag: enable rotor_drag or quadratic_drag with it";
  if (e.weak_motor.enabled && !(e.weak_motor.motor >= 1 && e.weak_motor.motor <= rotor_count &&
                                e.weak_motor.gain > 0.0 && std::isfinite(e.weak_motor.gain)))
    return "effects.weak_motor: motor must be 1.." + std::to_string(rotor_count) + " and gain positive";
  return {};
}

std::string format_vehicle_model(const VehicleModel& m) {
  YAML::Emitter y;
  y.SetDoublePrecision(9);
  y << YAML::BeginMap;
  y << YAML::Key << "name" << YAML::Value << m.name;
  if (!m.description.empty()) y << YAML::Key << "description" << YAML::Value << m.description;
  y << YAML::Key << "mass_kg" << YAML::Value << m.mass_kg;
  y << YAML::Key << "gravity_mps2" << YAML::Value << m.gravity_mps2;
  y << YAML::Key << "arm_length_m" << YAML::Value << m.arm_length_m;
  y << YAML::Key << "inertia_kgm2" << YAML::Value << YAML::Flow << YAML::BeginSeq << m.inertia_kgm2[0]
    << m.inertia_kgm2[1] << m.inertia_kgm2[2] << YAML::EndSeq;
  y << YAML::Key << "k_thrust" << YAML::Value << m.k_thrust;
  y << YAML::Key << "k_drag" << YAML::Value << m.k_drag;
  y << YAML::Key << "motor_time_constant_s" << YAML::Value << m.motor_time_constant_s;
  y << YAML::Key << "rotor_speed_min_radps" << YAML::Value << m.rotor_speed_min_radps;
  y << YAML::Key << "rotor_speed_max_radps" << YAML::Value << m.rotor_speed_max_radps;
  y << YAML::Key << "rotor_count" << YAML::Value << m.rotor_count;
  y << YAML::Key << "layout" << YAML::Value << (m.layout == RotorLayout::plus ? "plus" : "x");
  y << YAML::Key << "effects" << YAML::Value << YAML::BeginMap;
  ModelEffects e = m.effects;
  for (const auto& k : effect_keys(e)) {
    y << YAML::Key << k.name << YAML::Value << YAML::Flow << YAML::BeginMap;
    y << YAML::Key << "enabled" << YAML::Value << *k.enabled;
    for (const auto& [key, v] : k.params) y << YAML::Key << key << YAML::Value << *v;
    for (const auto& [key, v] : k.ints) y << YAML::Key << key << YAML::Value << *v;
    y << YAML::EndMap;
  }
  y << YAML::EndMap << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

std::string parse_vehicle_model(const std::string& yaml_text, VehicleModel& out) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return std::string("not valid YAML: ") + e.what();
  }
  if (!root.IsMap()) return "a vehicle model must be a YAML mapping";
  static const std::set<std::string> known = {
      "name", "mass_kg", "gravity_mps2", "arm_length_m", "inertia_kgm2", "k_thrust", "k_drag",
      "motor_time_constant_s", "rotor_speed_min_radps", "rotor_speed_max_radps", "rotor_count",
      "layout", "effects", "description"};
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) return "every key must be a plain name";
    const auto key = kv.first.as<std::string>();
    if (!known.count(key)) return "unknown key '" + key + "'";
  }
  VehicleModel m;
  std::string err;
  read(root, "name", m.name, err);
  read(root, "description", m.description, err);
  read(root, "mass_kg", m.mass_kg, err);
  read(root, "gravity_mps2", m.gravity_mps2, err);
  read(root, "arm_length_m", m.arm_length_m, err);
  read(root, "k_thrust", m.k_thrust, err);
  read(root, "k_drag", m.k_drag, err);
  read(root, "motor_time_constant_s", m.motor_time_constant_s, err);
  read(root, "rotor_speed_min_radps", m.rotor_speed_min_radps, err);
  read(root, "rotor_speed_max_radps", m.rotor_speed_max_radps, err);
  read(root, "rotor_count", m.rotor_count, err);
  std::vector<double> inertia;
  if (read(root, "inertia_kgm2", inertia, err) && err.empty()) {
    if (inertia.size() != 3) return "inertia_kgm2 needs three values [Jx, Jy, Jz]";
    m.inertia_kgm2 = {inertia[0], inertia[1], inertia[2]};
  }
  std::string layout;
  if (read(root, "layout", layout, err) && err.empty()) {
    if (layout == "plus") m.layout = RotorLayout::plus;
    else if (layout == "x") m.layout = RotorLayout::x;
    else return "layout must be 'plus' or 'x', not '" + layout + "'";
  }
  if (!err.empty()) return err;
  if (root["effects"] && !root["effects"].IsNull()) {
    if (auto e = parse_effects(root["effects"], m.effects); !e.empty()) return e;
  }
  if (auto v = validate(m); !v.empty()) return v;
  if (auto v = validate_effects(m.effects, m.mass_kg, m.rotor_count); !v.empty()) return v;
  out = m;
  return {};
}

std::string load_vehicle_model(const std::string& path, VehicleModel& out) {
  std::ifstream f(path);
  if (!f) return "cannot open vehicle model '" + path + "'";
  std::stringstream ss;
  ss << f.rdbuf();
  auto err = parse_vehicle_model(ss.str(), out);
  return err.empty() ? err : path + ": " + err;
}

std::string model_file_kind(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) return "";
    if (!root["kind"]) return "multirotor";
    return root["kind"].as<std::string>();
  } catch (const YAML::Exception&) {
    return "";
  }
}

std::string load_any_vehicle_model(const std::string& path, VehicleModel& out) {
  if (model_file_kind(path) != "heli2dof") return load_vehicle_model(path, out);
  Heli2DofModel h;
  if (auto err = load_heli2dof_model(path, h); !err.empty()) return err;
  VehicleModel m;
  m.kind = VehicleKind::heli2dof;
  m.heli = h;
  m.name = h.name;
  m.description = h.description;
  m.mass_kg = h.mass_kg;
  m.gravity_mps2 = h.gravity_mps2;
  m.rotor_count = 2;  // two motors, driven by voltage
  out = m;
  return {};
}

std::string validate(const VehicleModel& m) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(m.mass_kg)) return "mass_kg must be positive";
  if (!positive(m.gravity_mps2)) return "gravity_mps2 must be positive";
  if (!positive(m.arm_length_m)) return "arm_length_m must be positive";
  for (int i = 0; i < 3; ++i)
    if (!positive(m.inertia_kgm2[i])) return "inertia_kgm2 values must be positive";
  if (!positive(m.k_thrust)) return "k_thrust must be positive";
  if (!positive(m.k_drag)) return "k_drag must be positive";
  if (!positive(m.motor_time_constant_s)) return "motor_time_constant_s must be positive";
  if (m.rotor_count < 4 || m.rotor_count > kMaxRotors || m.rotor_count % 2 != 0)
    return "rotor_count must be 4, 6 or 8";
  if (!std::isfinite(m.rotor_speed_min_radps) || m.rotor_speed_min_radps < 0.0 ||
      !positive(m.rotor_speed_max_radps) || m.rotor_speed_max_radps <= m.rotor_speed_min_radps)
    return "need 0 <= rotor_speed_min_radps < rotor_speed_max_radps";
  if (m.hover_rotor_speed() <= m.rotor_speed_min_radps)
    return "rotor_speed_min_radps is not below the hover speed: the vehicle cannot hover";
  if (m.hover_rotor_speed() > 0.9 * m.rotor_speed_max_radps)
    return "rotor_speed_max_radps leaves less than 10 % margin above hover: the vehicle cannot be controlled";
  return {};
}

}  // namespace flight::model
