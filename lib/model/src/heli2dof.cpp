#include "flight/model/heli2dof.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include <Eigen/LU>
#include <yaml-cpp/yaml.h>

namespace flight::model {

double Heli2DofModel::yaw_inertia(double pitch) const {
  const double c = std::cos(pitch);
  return jy_kgm2 + mass_kg * arm_m * arm_m * c * c;
}

Heli2DofState heli2dof_derivative(const Heli2DofModel& m, const Heli2DofState& x, const Heli2DofInput& u,
                                  const Eigen::Vector2d& d) {
  const double p = x[0], pr = x[2], yr = x[3];
  const double ml2 = m.mass_kg * m.arm_m * m.arm_m;
  const double s = std::sin(p), c = std::cos(p);
  const double zeta = -ml2 * s * c * yr * yr - m.mass_kg * m.gravity_mps2 * m.arm_m * c;  // (3)
  const double aleph = 2.0 * ml2 * s * c * pr * yr;                                        // (4)
  const double tau_p = m.kp1_nm_per_v * u[0] + m.kp2_nm_per_v * u[1] - m.bp_nms * pr + zeta + d[0];
  const double tau_y = m.ky1_nm_per_v * u[0] + m.ky2_nm_per_v * u[1] - m.by_nms * yr + aleph + d[1];
  Heli2DofState dx;
  dx << pr, yr, tau_p / m.pitch_inertia(), tau_y / m.yaw_inertia(p);  // (1), (2)
  return dx;
}

double heli2dof_energy(const Heli2DofModel& m, const Heli2DofState& x) {
  return 0.5 * m.pitch_inertia() * x[2] * x[2] + 0.5 * m.yaw_inertia(x[0]) * x[3] * x[3] +
         m.mass_kg * m.gravity_mps2 * m.arm_m * std::sin(x[0]);
}

Heli2DofInput heli2dof_trim(const Heli2DofModel& m, double pitch0) {
  Eigen::Matrix2d k;
  k << m.kp1_nm_per_v, m.kp2_nm_per_v, m.ky1_nm_per_v, m.ky2_nm_per_v;
  const Eigen::Vector2d tau(m.mass_kg * m.gravity_mps2 * m.arm_m * std::cos(pitch0), 0.0);
  return k.fullPivLu().solve(tau);
}

Heli2DofLinear linearise_heli2dof(const Heli2DofModel& m, double pitch0) {
  Heli2DofLinear l;
  const double jp = m.pitch_inertia(), jy = m.yaw_inertia(pitch0);
  l.A.setZero();
  l.A(0, 2) = 1.0;
  l.A(1, 3) = 1.0;
  // d zeta / d pitch at rest: m g l sin(pitch0), zero at the paper's trim; the centripetal and
  // Coriolis terms are quadratic in the rates and vanish at rest.
  l.A(2, 0) = m.mass_kg * m.gravity_mps2 * m.arm_m * std::sin(pitch0) / jp;
  l.A(2, 2) = -m.bp_nms / jp;
  l.A(3, 3) = -m.by_nms / jy;
  l.B.setZero();
  l.B(2, 0) = m.kp1_nm_per_v / jp;
  l.B(2, 1) = m.kp2_nm_per_v / jp;
  l.B(3, 0) = m.ky1_nm_per_v / jy;
  l.B(3, 1) = m.ky2_nm_per_v / jy;
  l.C.setZero();
  l.C(0, 0) = 1.0;
  l.C(1, 1) = 1.0;
  l.trim_v = heli2dof_trim(m, pitch0);
  return l;
}

void Heli2DofPlant::step(double dt, const Heli2DofInput& volts, const Eigen::Vector2d& d) {
  Heli2DofInput u;
  for (int i = 0; i < 2; ++i) {
    const double v = std::isfinite(volts[i]) ? volts[i] : 0.0;
    u[i] = std::clamp(v, -m_.voltage_max_v[i], m_.voltage_max_v[i]);
  }
  applied_ = u;
  const Heli2DofState k1 = heli2dof_derivative(m_, x_, u, d);
  const Heli2DofState k2 = heli2dof_derivative(m_, x_ + 0.5 * dt * k1, u, d);
  const Heli2DofState k3 = heli2dof_derivative(m_, x_ + 0.5 * dt * k2, u, d);
  const Heli2DofState k4 = heli2dof_derivative(m_, x_ + dt * k3, u, d);
  x_ += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  t_ += dt;
  at_stop_ = false;
  if (x_[0] <= m_.pitch_limits_rad[0]) {
    x_[0] = m_.pitch_limits_rad[0];
    x_[2] = std::max(0.0, x_[2]);
    at_stop_ = true;
  } else if (x_[0] >= m_.pitch_limits_rad[1]) {
    x_[0] = m_.pitch_limits_rad[1];
    x_[2] = std::min(0.0, x_[2]);
    at_stop_ = true;
  }
}

std::string validate(const Heli2DofModel& m) {
  for (const auto& [name, v] : std::vector<std::pair<const char*, double>>{
           {"jp_kgm2", m.jp_kgm2}, {"jy_kgm2", m.jy_kgm2}, {"mass_kg", m.mass_kg}, {"arm_m", m.arm_m},
           {"gravity_mps2", m.gravity_mps2}, {"voltage_max_v[0]", m.voltage_max_v[0]},
           {"voltage_max_v[1]", m.voltage_max_v[1]}})
    if (!(v > 0.0) || !std::isfinite(v)) return std::string(name) + " must be positive";
  for (const auto& [name, v] : std::vector<std::pair<const char*, double>>{{"bp_nms", m.bp_nms}, {"by_nms", m.by_nms}})
    if (!(v >= 0.0) || !std::isfinite(v)) return std::string(name) + " must be >= 0";
  const double det = m.kp1_nm_per_v * m.ky2_nm_per_v - m.kp2_nm_per_v * m.ky1_nm_per_v;
  if (!std::isfinite(det) || std::abs(det) < 1e-12) return "the torque constants give a singular input map";
  if (!(m.pitch_limits_rad[0] < 0.0 && m.pitch_limits_rad[1] > 0.0 && m.pitch_limits_rad[1] < M_PI / 2 &&
        m.pitch_limits_rad[0] > -M_PI / 2))
    return "pitch_limits_rad must bracket 0 inside (-pi/2, pi/2)";
  const Heli2DofInput trim = heli2dof_trim(m, 0.0);
  if (std::abs(trim[0]) > m.voltage_max_v[0] || std::abs(trim[1]) > m.voltage_max_v[1])
    return "the voltage limits cannot hold pitch 0 against gravity";
  return "";
}

namespace {

template <typename T>
std::string read(const YAML::Node& n, const char* key, T& out) {
  if (!n[key]) return "";
  try {
    out = n[key].as<T>();
  } catch (const YAML::Exception& e) {
    return std::string("key '") + key + "': " + e.what();
  }
  return "";
}

std::string read_pair(const YAML::Node& n, const char* key, std::array<double, 2>& out) {
  if (!n[key]) return "";
  if (!n[key].IsSequence() || n[key].size() != 2) return std::string("key '") + key + "' must be a list of two numbers";
  std::vector<double> v;
  if (auto e = read(n, key, v); !e.empty()) return e;
  out = {v[0], v[1]};
  return "";
}

}  // namespace

std::string parse_heli2dof_model(const std::string& text, Heli2DofModel& out) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return std::string("not YAML: ") + e.what();
  }
  if (!n.IsMap()) return "a model file is a mapping";
  Heli2DofModel m;
  std::string kind = "heli2dof";
  const std::vector<std::pair<const char*, double*>> numbers = {
      {"kp1_nm_per_v", &m.kp1_nm_per_v}, {"kp2_nm_per_v", &m.kp2_nm_per_v}, {"ky1_nm_per_v", &m.ky1_nm_per_v},
      {"ky2_nm_per_v", &m.ky2_nm_per_v}, {"bp_nms", &m.bp_nms},           {"by_nms", &m.by_nms},
      {"jp_kgm2", &m.jp_kgm2},           {"jy_kgm2", &m.jy_kgm2},         {"mass_kg", &m.mass_kg},
      {"arm_m", &m.arm_m},               {"gravity_mps2", &m.gravity_mps2}};
  for (const auto& kv : n) {
    const auto key = kv.first.as<std::string>();
    std::string err;
    const auto it = std::find_if(numbers.begin(), numbers.end(), [&](const auto& p) { return key == p.first; });
    if (it != numbers.end()) err = read(n, it->first, *it->second);
    else if (key == "name") err = read(n, "name", m.name);
    else if (key == "description") err = read(n, "description", m.description);
    else if (key == "kind") err = read(n, "kind", kind);
    else if (key == "voltage_max_v") err = read_pair(n, "voltage_max_v", m.voltage_max_v);
    else if (key == "pitch_limits_rad") err = read_pair(n, "pitch_limits_rad", m.pitch_limits_rad);
    else err = "unknown key '" + key + "'";
    if (!err.empty()) return err;
  }
  if (kind != "heli2dof") return "kind must be heli2dof (got '" + kind + "')";
  if (auto bad = validate(m); !bad.empty()) return bad;
  out = m;
  return "";
}

std::string load_heli2dof_model(const std::string& path, Heli2DofModel& out) {
  std::ifstream f(path);
  if (!f) return "cannot read model file " + path;
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string err = parse_heli2dof_model(ss.str(), out);
  return err.empty() ? err : path + ": " + err;
}

}  // namespace flight::model
