#include "csv_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "rotor_spikes.hpp"

namespace flight::modelfit {

namespace {

// Above this share of rejected rotor-speed samples the speeds are dropped (the model is then driven
// from the commands).
constexpr double kMaxRepairedShare = 0.2;

struct Stream {
  std::vector<size_t> index;  // column positions in the CSV
  double scale = 1.0, gain = 1.0, offset = 0.0, max = kDefaultMaxRotorSpeed_radps;
  std::string order;
};

struct Spec {
  const char* key;
  size_t need;           // columns, 0: any number
  bool required;
  std::set<std::string> keys;  // besides column / columns
  Stream* s;
};

const std::set<std::string> kTopKeys = {"time",          "position", "orientation", "velocity",        "body_rates",
                                        "commands",      "rotor_speeds", "accelerometer", "gyro", "battery_voltage",
                                        "ground_height_m"};

std::string listed(const std::set<std::string>& keys) {
  std::string l;
  for (const auto& k : keys) l += (l.empty() ? "" : ", ") + k;
  return l;
}

std::string stream(const YAML::Node& root, const Spec& spec, const std::map<std::string, size_t>& header) {
  const std::string key = spec.key;
  const YAML::Node n = root[key];
  if (!n) return spec.required ? "column map: '" + key + "' is missing" : "";
  if (!n.IsMap()) return "column map: '" + key + "' must be a map (column or columns, and its units)";
  Stream& s = *spec.s;
  try {
    for (const auto& kv : n) {
      const auto k = kv.first.as<std::string>();
      if (k != "column" && k != "columns" && !spec.keys.count(k))
        return "column map: '" + key + "' has an unknown key '" + k + "' (it takes column or columns" +
               (spec.keys.empty() ? "" : ", " + listed(spec.keys)) + ")";
    }
    std::vector<std::string> cols;
    if (n["column"]) cols.push_back(n["column"].as<std::string>());
    if (n["columns"]) cols = n["columns"].as<std::vector<std::string>>();
    if (cols.empty()) return "column map: '" + key + "' names no column";
    if (spec.need && cols.size() != spec.need) return "column map: '" + key + "' needs " + std::to_string(spec.need) + " columns";
    for (const auto& c : cols) {
      const auto it = header.find(c);
      if (it == header.end()) return "column map: '" + key + "': no column '" + c + "' in the CSV";
      s.index.push_back(it->second);
    }
    for (auto [name, v] : {std::pair{"scale", &s.scale}, {"gain", &s.gain}, {"offset", &s.offset}, {"max", &s.max}}) {
      if (!n[name]) continue;
      *v = n[name].as<double>();
      // A zero gain or scale makes every sample the same; a NaN one makes every sample missing.
      const bool zero_ok = std::string(name) == "offset";
      if (!std::isfinite(*v) || (!zero_ok && *v == 0.0))
        return "column map: '" + key + "." + name + "' must be a finite" + (zero_ok ? "" : ", non-zero") + " number";
    }
    if (n["order"]) s.order = n["order"].as<std::string>();
  } catch (const YAML::Exception& e) {
    return "column map: '" + key + "': " + e.what();
  }
  return {};
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  return cells;
}

// NaN unless the whole cell, spaces aside, is a finite number.
double number(const std::string& cell) {
  const char* b = cell.c_str();
  while (*b == ' ' || *b == '\t') ++b;
  char* end = nullptr;
  const double v = std::strtod(b, &end);
  if (end == b) return NAN;
  while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
  return *end == '\0' && std::isfinite(v) ? v : NAN;
}

}  // namespace

std::string load_csv(const std::string& csv_path, const std::string& map_path, FlightLog& out) {
  SourceReport ignored;
  return load_csv(csv_path, map_path, out, ignored);
}

std::string load_csv(const std::string& csv_path, const std::string& map_path, FlightLog& out, SourceReport& report) {
  report = SourceReport{};
  report.join = "rows";
  report.state = "the CSV's state columns";
  std::ifstream f(csv_path);
  if (!f) return "cannot open " + csv_path;
  YAML::Node root;
  try {
    root = YAML::LoadFile(map_path);
  } catch (const YAML::Exception& e) {
    return map_path + ": " + e.what();
  }
  if (!root.IsMap()) return map_path + ": a column map is a YAML map of streams";
  for (const auto& kv : root)
    if (const auto k = kv.first.as<std::string>(); !kTopKeys.count(k))
      return map_path + ": column map: unknown key '" + k + "' (known: " + listed(kTopKeys) + ")";
  std::string line;
  if (!std::getline(f, line)) return csv_path + ": empty";
  std::map<std::string, size_t> header;
  const auto names = split(line);
  for (size_t i = 0; i < names.size(); ++i) header[names[i]] = i;
  Stream time, pos, att, vel, rates, cmd, spd, acc, gyr, bat;
  const std::vector<Spec> specs = {
      {"time", 1, true, {"scale"}, &time},          {"position", 3, true, {"scale"}, &pos},
      {"orientation", 4, true, {"order"}, &att},    {"velocity", 3, true, {"scale"}, &vel},
      {"body_rates", 3, true, {"scale"}, &rates},   {"commands", 0, true, {"gain", "offset"}, &cmd},
      {"rotor_speeds", 0, false, {"scale", "max"}, &spd}, {"accelerometer", 3, false, {"scale"}, &acc},
      {"gyro", 3, false, {"scale"}, &gyr},          {"battery_voltage", 1, false, {"scale"}, &bat}};
  for (const auto& spec : specs)
    if (auto e = stream(root, spec, header); !e.empty()) return map_path + ": " + e;
  if (att.order != "xyzw" && att.order != "wxyz") return map_path + ": orientation.order must be xyzw or wxyz";
  if (cmd.index.size() > static_cast<size_t>(model::kMaxRotors))
    return map_path + ": commands has more columns than the " + std::to_string(model::kMaxRotors) + " rotors a model can have";
  if (!spd.index.empty() && spd.index.size() != cmd.index.size())
    return map_path + ": rotor_speeds needs as many columns as commands (" + std::to_string(cmd.index.size()) + ")";
  out = FlightLog{};
  out.rotors = static_cast<int>(cmd.index.size());
  std::vector<double> row;
  double t0 = NAN;
  size_t skipped = 0, first_skipped_line = 0, missing_optional = 0, line_no = 1;
  std::string first_skipped_column;
  // Required streams: a missing cell skips the row (nothing can stand in for a state or a command).
  std::vector<std::pair<const Stream*, const char*>> required = {{&time, "time"},           {&pos, "position"},
                                                                 {&att, "orientation"},     {&vel, "velocity"},
                                                                 {&rates, "body_rates"},    {&cmd, "commands"}};
  while (std::getline(f, line)) {
    ++line_no;
    const auto cells = split(line);
    if (cells.size() < names.size() && line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank line
    row.assign(names.size(), NAN);
    for (size_t i = 0; i < std::min(cells.size(), names.size()); ++i) row[i] = number(cells[i]);
    const char* hole = nullptr;
    for (const auto& [s, what] : required)
      for (const size_t i : s->index)
        if (!hole && std::isnan(row[i])) hole = what, first_skipped_column = names[i];
    if (hole) {
      if (skipped++ == 0) first_skipped_line = line_no;
      continue;
    }
    auto v3 = [&](const Stream& s) -> Eigen::Vector3d {
      return Eigen::Vector3d(row[s.index[0]], row[s.index[1]], row[s.index[2]]) * s.scale;
    };
    const double t = row[time.index[0]] * time.scale;
    if (std::isnan(t0)) t0 = t;
    if (!out.t.empty() && !(t - t0 > out.t.back())) continue;
    out.t.push_back(t - t0);
    out.position.push_back(v3(pos));
    out.velocity.push_back(v3(vel));
    out.omega.push_back(v3(rates));
    const auto& a = att.index;
    out.attitude.push_back(att.order == "xyzw" ? Eigen::Quaterniond(row[a[3]], row[a[0]], row[a[1]], row[a[2]])
                                               : Eigen::Quaterniond(row[a[0]], row[a[1]], row[a[2]], row[a[3]]));
    Rotors c{};
    bool spinning = true;
    for (size_t i = 0; i < cmd.index.size(); ++i) {
      const double x = row[cmd.index[i]];
      spinning = spinning && x > 0.0;
      c[i] = cmd.gain * x + cmd.offset;
    }
    out.command.push_back(c);
    if (!spd.index.empty()) {
      Rotors w{};
      for (size_t i = 0; i < spd.index.size(); ++i) w[i] = row[spd.index[i]] * spd.scale;  // NaN: repaired below
      out.speed.push_back(w);
    }
    if (!acc.index.empty()) missing_optional += !v3(acc).allFinite(), out.accel.push_back(v3(acc));
    if (!gyr.index.empty()) missing_optional += !v3(gyr).allFinite(), out.gyro.push_back(v3(gyr));
    if (!bat.index.empty()) missing_optional += std::isnan(row[bat.index[0]]), out.battery_v.push_back(row[bat.index[0]] * bat.scale);
    out.airborne.push_back(spinning ? 1 : 0);
  }
  if (out.t.empty()) return csv_path + ": no usable rows";
  if (skipped)
    report.warnings.push_back(std::to_string(skipped) + " rows skipped: a required cell was empty or not a number (first at line " +
                              std::to_string(first_skipped_line) + ", column '" + first_skipped_column + "')");
  if (missing_optional)
    report.warnings.push_back(std::to_string(missing_optional) +
                              " samples of the accelerometer, gyro or battery voltage are missing (empty or not a number)");
  if (!spd.index.empty()) {
    const size_t bad = reject_rotor_spikes(out.speed, out.rotors, spd.max);
    // Interpolation bridges a lost sample, not a stream that is mostly wrong.
    const bool too_many = static_cast<double>(bad) > kMaxRepairedShare * static_cast<double>(out.size() * spd.index.size());
    if (bad > 0)
      report.warnings.push_back(std::to_string(bad) + " rotor-speed samples rejected (missing, beyond " +
                                std::to_string(static_cast<long>(spd.max)) + " rad/s or a spike)" +
                                (too_many ? ": too many to interpolate, the rotor speeds are not used" : " and interpolated"));
    if (too_many) out.speed.clear();
  }
  double ground = out.position.front().z();
  if (root["ground_height_m"]) {
    try {
      ground = root["ground_height_m"].as<double>();
    } catch (const YAML::Exception& e) {
      return map_path + ": ground_height_m: " + e.what();
    }
  }
  for (size_t k = 0; k < out.size(); ++k) {
    out.airborne[k] = out.airborne[k] && out.position[k].z() > ground + 0.03;
    // Heights relative to the ground, as the model's ground effect expects.
    out.position[k].z() -= ground;
  }
  mask_row_gaps(out, report);
  if (auto e = out.check(); !e.empty()) return csv_path + ": " + e;
  return coverage_error(csv_path, report);
}

}  // namespace flight::modelfit
