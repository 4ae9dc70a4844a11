#include "follow_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

namespace flight::sitl {

nlohmann::json read_flightd_events(const std::string& log_path, int64_t t0_ns) {
  nlohmann::json events = nlohmann::json::array();
  std::ifstream log(log_path);
  std::string line;
  const std::string tag = "event at ";
  while (std::getline(log, line)) {
    const auto at = line.find(tag);
    if (at == std::string::npos) continue;
    const auto colon = line.find(" s: ", at);
    if (colon == std::string::npos) continue;
    const double t = std::atof(line.c_str() + at + tag.size());
    events.push_back({{"t_s", t - static_cast<double>(t0_ns) * 1e-9}, {"text", line.substr(colon + 4)}});
  }
  return events;
}

nlohmann::json ground_report(const std::vector<TruthPoint>& truth, const nlohmann::json& events,
                             const std::array<double, 3>& station, int64_t t0_ns) {
  if (truth.empty()) return nlohmann::json::object();
  auto dist = [&](const std::array<double, 3>& p) {
    return std::sqrt((p[0] - station[0]) * (p[0] - station[0]) + (p[1] - station[1]) * (p[1] - station[1]) +
                     (p[2] - station[2]) * (p[2] - station[2]));
  };
  double max_d = 0, loss_t = -1, loss_d = -1;
  for (const auto& e : events)
    if (e["text"].get<std::string>().find("setpoint link lost (") != std::string::npos) {
      loss_t = e["t_s"].get<double>();
      break;
    }
  nlohmann::json series = nlohmann::json::array();
  int64_t next_ns = truth.front().stamp_ns;
  for (const auto& t : truth) {
    const double d = dist(t.p), ts = static_cast<double>(t.stamp_ns - t0_ns) * 1e-9;
    max_d = std::max(max_d, d);
    if (loss_t >= 0 && loss_d < 0 && ts >= loss_t) loss_d = d;
    if (t.stamp_ns >= next_ns) {  // 10 Hz is plenty for a plot of distance
      series.push_back({ts, d});
      next_ns = t.stamp_ns + 100'000'000;
    }
  }
  const auto& last = truth.back().p;
  return {{"station_m", station},        {"max_distance_m", max_d},       {"final_distance_m", dist(last)},
          {"final_position_m", last},    {"setpoint_loss_t_s", loss_t}, {"distance_at_setpoint_loss_m", loss_d},
          {"distance_series", series}};
}

}  // namespace flight::sitl
