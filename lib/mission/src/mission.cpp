#include "flight/mission/mission.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <yaml-cpp/yaml.h>

namespace flight::mission {

namespace {

// Circle: the angle rate rises linearly from 0 to 2 pi / period over one period, holds, and
// falls back to 0 over one period, so the reference starts and ends at rest without a jump in
// velocity; the total angle is laps * 2 pi, ending where it began.
void circle_reference(const Item& it, double t, const std::array<double, 3>& start, Reference& r) {
  const double w = 2.0 * M_PI / it.period_s, tr = it.period_s;
  const double total = tr + it.laps * it.period_s;  // ramp up + constant + ramp down
  t = std::clamp(t, 0.0, total);
  double th = 0, th_d = 0, th_dd = 0;
  if (t < tr) {
    th_dd = w / tr;
    th_d = th_dd * t;
    th = 0.5 * th_dd * t * t;
  } else if (t < total - tr) {
    th_d = w;
    th = 0.5 * w * tr + w * (t - tr);
  } else {
    const double rem = total - t;
    th_dd = -w / tr;
    th_d = w / tr * rem;
    th = 2.0 * M_PI * it.laps - 0.5 * (w / tr) * rem * rem;
  }
  const double c = std::cos(th), s = std::sin(th), rad = it.radius_m;
  // The centre is radius_m in -x of the start, so theta = 0 is the start point.
  r.position_m = {start[0] - rad + rad * c, start[1] + rad * s, start[2]};
  r.velocity_mps = {-rad * s * th_d, rad * c * th_d, 0.0};
  r.acceleration_mps2 = {-rad * (s * th_dd + c * th_d * th_d), rad * (c * th_dd - s * th_d * th_d), 0.0};
}

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }

std::string parse_item(const YAML::Node& n, size_t index, Item& it) {
  const std::string where = "item " + std::to_string(index + 1) + ": ";
  if (!n.IsMap()) return where + "must be a mapping";
  static const std::set<std::string> known = {"type", "name", "duration_s", "yaw_rad", "altitude_m", "climb_mps",
                                              "descent_mps", "position_m", "points", "segment_s", "radius_m", "period_s",
                                              "laps", "swap", "swap_params", "swap_after_s"};
  for (const auto& kv : n)
    if (!known.count(kv.first.as<std::string>())) return where + "unknown key '" + kv.first.as<std::string>() + "'";
  const auto type = n["type"] ? n["type"].as<std::string>() : std::string();
  if (type == "takeoff") it.type = ItemType::takeoff;
  else if (type == "hover") it.type = ItemType::hover;
  else if (type == "goto") it.type = ItemType::go_to;
  else if (type == "waypoints") it.type = ItemType::waypoints;
  else if (type == "land") it.type = ItemType::land;
  else if (type == "circle") it.type = ItemType::circle;
  else return where + "type must be takeoff, hover, goto, waypoints, circle or land (got '" + type + "')";
  it.name = n["name"] ? n["name"].as<std::string>() : type;
  if (n["yaw_rad"]) it.yaw_rad = n["yaw_rad"].as<double>();
  if (n["altitude_m"]) it.altitude_m = n["altitude_m"].as<double>();
  if (n["climb_mps"]) it.climb_mps = n["climb_mps"].as<double>();
  if (n["descent_mps"]) it.descent_mps = n["descent_mps"].as<double>();
  if (n["segment_s"]) it.segment_s = n["segment_s"].as<double>();
  if (n["radius_m"]) it.radius_m = n["radius_m"].as<double>();
  if (n["period_s"]) it.period_s = n["period_s"].as<double>();
  if (n["laps"]) it.laps = n["laps"].as<int>();
  if (n["swap"]) it.swap = n["swap"].as<std::string>();
  if (n["swap_params"]) it.swap_params = n["swap_params"].as<std::string>();
  if (n["swap"] && it.swap.empty()) return where + "swap needs a controller name or path";
  if (n["swap_after_s"]) it.swap_after_s = n["swap_after_s"].as<double>();
  if (it.type == ItemType::circle && !(finite_positive(it.radius_m) && it.radius_m <= 50.0 && finite_positive(it.period_s) && it.laps >= 1))
    return where + "circle needs radius_m in (0, 50], period_s > 0 and laps >= 1";
  if (!finite_positive(it.climb_mps) || !finite_positive(it.descent_mps) || !finite_positive(it.segment_s))
    return where + "climb_mps, descent_mps and segment_s must be positive";
  if (!std::isfinite(it.yaw_rad)) return where + "yaw_rad must be finite";
  if (n["position_m"]) {
    auto v = n["position_m"].as<std::vector<double>>();
    if (v.size() != 3) return where + "position_m needs [x, y, z]";
    it.position_m = {v[0], v[1], v[2]};
  } else if (it.type == ItemType::go_to) {
    return where + "goto needs position_m";
  }
  if (n["points"]) {
    for (const auto& p : n["points"]) {
      auto v = p.as<std::vector<double>>();
      if (v.size() != 3) return where + "each point needs [x, y, z]";
      it.points.push_back({v[0], v[1], v[2]});
    }
  }
  if (it.type == ItemType::waypoints && it.points.empty()) return where + "waypoints needs points";
  if (it.type == ItemType::takeoff && !(it.altitude_m > 0.0 && it.altitude_m < 100.0))
    return where + "takeoff altitude_m must be in (0, 100)";
  for (const auto& p : it.points)
    for (double c : p)
      if (!std::isfinite(c)) return where + "points must be finite";
  for (double c : it.position_m)
    if (!std::isfinite(c)) return where + "position_m must be finite";
  double dflt = 0.0;
  switch (it.type) {
    case ItemType::takeoff: dflt = it.altitude_m / it.climb_mps + 2.0; break;
    case ItemType::waypoints: dflt = it.segment_s * static_cast<double>(it.points.size()); break;
    case ItemType::land: dflt = 10.0; break;
    case ItemType::circle: dflt = it.period_s * (it.laps + 1); break;
    default: break;
  }
  it.duration_s = n["duration_s"] ? n["duration_s"].as<double>() : dflt;
  if (!finite_positive(it.duration_s)) return where + "duration_s must be positive";
  if (!(it.swap_after_s >= 0.0 && it.swap_after_s < it.duration_s)) return where + "swap_after_s must be in [0, duration_s)";
  if (it.type == ItemType::circle && n["duration_s"] && it.duration_s < dflt)
    return where + "circle duration_s must cover its laps (at least period_s * (laps + 1))";
  return {};
}

}  // namespace

std::string Mission::parse(const std::string& text, Mission& out) {
  Mission m;
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap() || !root["items"] || !root["items"].IsSequence() || root["items"].size() == 0)
      return "a mission needs a non-empty 'items' list";
    m.name_ = root["name"] ? root["name"].as<std::string>() : "mission";
    double t = 0.0;
    for (size_t i = 0; i < root["items"].size(); ++i) {
      Item it;
      if (auto err = parse_item(root["items"][i], i, it); !err.empty()) return err;
      it.start_s = t;
      t += it.duration_s;
      m.items_.push_back(std::move(it));
    }
  } catch (const YAML::Exception& e) {
    return std::string("mission: ") + e.what();
  }
  out = std::move(m);
  return {};
}

std::string Mission::load(const std::string& path, Mission& out) {
  std::ifstream f(path);
  if (!f) return "cannot open mission '" + path + "'";
  std::stringstream ss;
  ss << f.rdbuf();
  auto err = parse(ss.str(), out);
  if (!err.empty()) return path + ": " + err;
  // A relative swap_params is relative to the mission file, wherever flightd runs.
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  for (auto& it : out.items_)
    if (!it.swap_params.empty() && std::filesystem::path(it.swap_params).is_relative())
      it.swap_params = (dir / it.swap_params).lexically_normal().string();
  return {};
}

double Mission::duration_s() const {
  return items_.empty() ? 0.0 : items_.back().start_s + items_.back().duration_s;
}

Reference Mission::reference(double t, const std::array<double, 3>& origin) const {
  Reference r;
  // Where the previous items left the reference: each item starts from the end of the last one.
  std::array<double, 3> hold = origin;
  double yaw = 0.0;
  for (size_t i = 0; i < items_.size(); ++i) {
    const Item& it = items_[i];
    const double local = t - it.start_s;
    std::array<double, 3> end = hold;
    switch (it.type) {
      case ItemType::takeoff: end = {hold[0], hold[1], origin[2] + it.altitude_m}; break;
      case ItemType::hover: break;
      case ItemType::go_to: end = it.position_m; break;
      case ItemType::waypoints: end = it.points.back(); break;
      case ItemType::land: end = {hold[0], hold[1], origin[2] - 0.3}; break;
      case ItemType::circle: break;  // ends where it began
    }
    if (local >= 0.0 && local < it.duration_s) {
      r.phase = static_cast<int>(i);
      r.yaw_rad = it.yaw_rad;
      r.position_m = hold;
      switch (it.type) {
        case ItemType::takeoff:
        case ItemType::land: {
          // Constant-rate ramp in z: a step would saturate the climb and overshoot.
          const double rate = it.type == ItemType::takeoff ? it.climb_mps : -it.descent_mps;
          const double z = hold[2] + rate * local;
          const bool moving = it.type == ItemType::takeoff ? z < end[2] : z > end[2];
          r.position_m[2] = moving ? z : end[2];
          r.velocity_mps[2] = moving ? rate : 0.0;
          r.landing = it.type == ItemType::land;
          break;
        }
        case ItemType::hover: break;
        case ItemType::go_to: r.position_m = it.position_m; break;
        case ItemType::waypoints: {
          const auto k = std::min(it.points.size() - 1, static_cast<size_t>(local / it.segment_s));
          r.position_m = it.points[k];
          break;
        }
        case ItemType::circle: circle_reference(it, local, hold, r); break;
      }
      return r;
    }
    hold = end;
    yaw = it.yaw_rad;
  }
  r.position_m = hold;
  r.yaw_rad = yaw;
  r.finished = t >= duration_s();
  r.landing = !items_.empty() && items_.back().type == ItemType::land;
  return r;
}

}  // namespace flight::mission
