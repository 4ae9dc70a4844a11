#include "csv_source.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace flight::modelfit {

namespace {

struct Stream {
  std::vector<size_t> index;  // column positions in the CSV
  double scale = 1.0, gain = 1.0, offset = 0.0;
  std::string order;
};

std::string stream(const YAML::Node& root, const char* key, const std::map<std::string, size_t>& header, size_t need,
                   bool required, Stream& s) {
  const YAML::Node n = root[key];
  if (!n) return required ? std::string("column map: '") + key + "' is missing" : "";
  try {
    std::vector<std::string> cols;
    if (n["column"]) cols.push_back(n["column"].as<std::string>());
    if (n["columns"]) cols = n["columns"].as<std::vector<std::string>>();
    if (need && cols.size() != need) return std::string("column map: '") + key + "' needs " + std::to_string(need) + " columns";
    for (const auto& c : cols) {
      const auto it = header.find(c);
      if (it == header.end()) return std::string("column map: '") + key + "': no column '" + c + "' in the CSV";
      s.index.push_back(it->second);
    }
    if (n["scale"]) s.scale = n["scale"].as<double>();
    if (n["gain"]) s.gain = n["gain"].as<double>();
    if (n["offset"]) s.offset = n["offset"].as<double>();
    if (n["order"]) s.order = n["order"].as<std::string>();
  } catch (const YAML::Exception& e) {
    return std::string("column map: '") + key + "': " + e.what();
  }
  return {};
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  return cells;
}

}  // namespace

std::string load_csv(const std::string& csv_path, const std::string& map_path, FlightLog& out) {
  std::ifstream f(csv_path);
  if (!f) return "cannot open " + csv_path;
  YAML::Node root;
  try {
    root = YAML::LoadFile(map_path);
  } catch (const YAML::Exception& e) {
    return map_path + ": " + e.what();
  }
  std::string line;
  if (!std::getline(f, line)) return csv_path + ": empty";
  std::map<std::string, size_t> header;
  const auto names = split(line);
  for (size_t i = 0; i < names.size(); ++i) header[names[i]] = i;
  Stream time, pos, att, vel, rates, cmd, spd;
  for (auto [key, need, req, s] : std::vector<std::tuple<const char*, size_t, bool, Stream*>>{
           {"time", 1, true, &time}, {"position", 3, true, &pos}, {"orientation", 4, true, &att},
           {"velocity", 3, true, &vel}, {"body_rates", 3, true, &rates}, {"commands", 0, true, &cmd},
           {"rotor_speeds", 0, false, &spd}})
    if (auto e = stream(root, key, header, need, req, *s); !e.empty()) return map_path + ": " + e;
  if (att.order != "xyzw" && att.order != "wxyz") return map_path + ": orientation.order must be xyzw or wxyz";
  if (cmd.index.empty()) return map_path + ": commands needs at least four columns";
  out = FlightLog{};
  std::vector<double> row;
  double t0 = NAN;
  while (std::getline(f, line)) {
    const auto cells = split(line);
    if (cells.size() < names.size()) continue;
    row.resize(cells.size());
    for (size_t i = 0; i < cells.size(); ++i) row[i] = std::strtod(cells[i].c_str(), nullptr);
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
    for (size_t i = 0; i < cmd.index.size() && i < c.size(); ++i) {
      const double x = row[cmd.index[i]];
      spinning = spinning && x > 0.0;
      c[i] = cmd.gain * x + cmd.offset;
    }
    out.command.push_back(c);
    if (!spd.index.empty()) {
      Rotors w{};
      for (size_t i = 0; i < spd.index.size() && i < w.size(); ++i) w[i] = row[spd.index[i]] * spd.scale;
      out.speed.push_back(w);
    }
    out.airborne.push_back(spinning ? 1 : 0);
  }
  if (out.t.empty()) return csv_path + ": no rows";
  const double ground = root["ground_height_m"] ? root["ground_height_m"].as<double>() : out.position.front().z();
  for (size_t k = 0; k < out.size(); ++k) {
    out.airborne[k] = out.airborne[k] && out.position[k].z() > ground + 0.03;
    // Heights relative to the ground, as the model's ground effect expects.
    out.position[k].z() -= ground;
  }
  return out.check();
}

}  // namespace flight::modelfit
