#include "flight/link/link_model.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <yaml-cpp/yaml.h>

namespace flight::link {

namespace {
std::string check_keys(const YAML::Node& n, const std::set<std::string>& allowed, const std::string& where) {
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    if (!allowed.count(k)) return where + ": unknown key '" + k + "'";
  }
  return "";
}
bool probability(double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; }
}  // namespace

std::string parse_link_config(const YAML::Node& n, LinkConfig& c) {
  try {
    if (!n || !n.IsMap()) return "link: expected a mapping";
    if (auto e = check_keys(n, {"latency_s", "latency_exp_mean_s", "loss", "fifo", "burst", "range", "outage"}, "link"); !e.empty()) return e;
    if (n["latency_s"]) c.latency_s = n["latency_s"].as<double>();
    if (n["latency_exp_mean_s"]) c.latency_exp_mean_s = n["latency_exp_mean_s"].as<double>();
    if (n["loss"]) c.loss = n["loss"].as<double>();
    if (n["fifo"]) c.fifo = n["fifo"].as<bool>();
    if (!(c.latency_s >= 0 && c.latency_s < 10) || !(c.latency_exp_mean_s >= 0 && c.latency_exp_mean_s < 10))
      return "link: latency_s and latency_exp_mean_s must be within 0..10 s";
    if (!probability(c.loss)) return "link: loss must be a probability (0..1)";
    if (const auto b = n["burst"]) {
      if (auto e = check_keys(b, {"enabled", "p_good_to_bad", "p_bad_to_good", "loss_good", "loss_bad"}, "link.burst"); !e.empty()) return e;
      auto& g = c.burst;
      g.enabled = b["enabled"] ? b["enabled"].as<bool>() : true;
      if (b["p_good_to_bad"]) g.p_good_to_bad = b["p_good_to_bad"].as<double>();
      if (b["p_bad_to_good"]) g.p_bad_to_good = b["p_bad_to_good"].as<double>();
      if (b["loss_good"]) g.loss_good = b["loss_good"].as<double>();
      if (b["loss_bad"]) g.loss_bad = b["loss_bad"].as<double>();
      if (!probability(g.p_good_to_bad) || !probability(g.p_bad_to_good) || !probability(g.loss_good) || !probability(g.loss_bad))
        return "link.burst: every value must be a probability (0..1)";
      if (g.p_bad_to_good == 0.0 && g.p_good_to_bad > 0.0) return "link.burst: p_bad_to_good 0 never leaves the bad state";
    }
    if (const auto r = n["range"]) {
      if (auto e = check_keys(r, {"enabled", "tx_power_dbm", "sensitivity_dbm", "path_loss_exponent", "station_m"}, "link.range"); !e.empty()) return e;
      auto& g = c.range;
      g.enabled = r["enabled"] ? r["enabled"].as<bool>() : true;
      if (r["tx_power_dbm"]) g.tx_power_dbm = r["tx_power_dbm"].as<double>();
      if (r["sensitivity_dbm"]) g.sensitivity_dbm = r["sensitivity_dbm"].as<double>();
      if (r["path_loss_exponent"]) g.path_loss_exponent = r["path_loss_exponent"].as<double>();
      if (r["station_m"]) {
        const auto s = r["station_m"].as<std::vector<double>>();
        if (s.size() != 3) return "link.range.station_m: expected [x, y, z]";
        g.station_m = {s[0], s[1], s[2]};
      }
      if (!(g.path_loss_exponent >= 1.0 && g.path_loss_exponent <= 8.0)) return "link.range.path_loss_exponent must be within 1..8";
      if (!(g.tx_power_dbm > g.sensitivity_dbm)) return "link.range: tx_power_dbm must exceed sensitivity_dbm";
    }
    if (const auto o = n["outage"]) {
      if (auto e = check_keys(o, {"enabled", "start_s", "end_s"}, "link.outage"); !e.empty()) return e;
      auto& g = c.outage;
      g.enabled = o["enabled"] ? o["enabled"].as<bool>() : true;
      if (o["start_s"]) g.start_s = o["start_s"].as<double>();
      if (o["end_s"]) g.end_s = o["end_s"].as<double>();
      if (!(g.start_s >= 0 && std::isfinite(g.start_s)) || !(g.end_s > g.start_s))
        return "link.outage: need 0 <= start_s < end_s";
    }
    return "";
  } catch (const YAML::Exception& e) {
    return std::string("link: ") + e.what();
  }
}

std::string load_link_config(const std::string& path, LinkConfig& out) {
  try {
    const YAML::Node doc = YAML::LoadFile(path);
    const YAML::Node n = doc["link"] ? doc["link"] : doc;
    if (auto e = parse_link_config(n, out); !e.empty()) return path + ": " + e;
    return "";
  } catch (const YAML::Exception& e) {
    return path + ": " + e.what();
  }
}

LinkModel::LinkModel(LinkConfig cfg, uint64_t seed) : cfg_(cfg), rng_(seed) {}

double LinkModel::received_power_dbm(const LinkConfig::Range& r, double d) {
  // Closer than 1 m the model's reference distance: full power.
  return r.tx_power_dbm - 10.0 * r.path_loss_exponent * std::log10(std::max(d, 1.0));
}

double LinkModel::max_range_m(const LinkConfig::Range& r) {
  return std::pow(10.0, (r.tx_power_dbm - r.sensitivity_dbm) / (10.0 * r.path_loss_exponent));
}

double LinkModel::stationary_burst_loss(const LinkConfig::GilbertElliott& g) {
  const double s = g.p_good_to_bad + g.p_bad_to_good;
  const double pi_bad = s > 0 ? g.p_good_to_bad / s : 0.0;
  return pi_bad * g.loss_bad + (1.0 - pi_bad) * g.loss_good;
}

std::optional<uint64_t> LinkModel::transmit(uint64_t t_ns, const std::array<double, 3>& v) {
  ++stats_.sent;
  if (!first_ns_) first_ns_ = t_ns;
  if (cfg_.outage.enabled) {
    const double since = static_cast<double>(t_ns - *first_ns_) * 1e-9;
    if (since >= cfg_.outage.start_s && since < cfg_.outage.end_s) {
      ++stats_.lost_outage;
      return std::nullopt;
    }
  }
  if (cfg_.range.enabled) {
    const auto& s = cfg_.range.station_m;
    const double d = std::sqrt((v[0] - s[0]) * (v[0] - s[0]) + (v[1] - s[1]) * (v[1] - s[1]) + (v[2] - s[2]) * (v[2] - s[2]));
    if (received_power_dbm(cfg_.range, d) < cfg_.range.sensitivity_dbm) {
      ++stats_.lost_range;
      return std::nullopt;
    }
  }
  if (cfg_.burst.enabled) {
    // The chain moves once per sample, then the state's loss probability applies.
    const double flip = bad_ ? cfg_.burst.p_bad_to_good : cfg_.burst.p_good_to_bad;
    if (u_(rng_) < flip) bad_ = !bad_;
    if (u_(rng_) < (bad_ ? cfg_.burst.loss_bad : cfg_.burst.loss_good)) {
      ++stats_.lost_burst;
      return std::nullopt;
    }
  }
  if (cfg_.loss > 0 && u_(rng_) < cfg_.loss) {
    ++stats_.lost_random;
    return std::nullopt;
  }
  double delay = cfg_.latency_s;
  if (cfg_.latency_exp_mean_s > 0) delay += std::exponential_distribution<double>(1.0 / cfg_.latency_exp_mean_s)(rng_);
  uint64_t at = t_ns + static_cast<uint64_t>(std::llround(delay * 1e9));
  if (at < last_delivery_ns_) {
    if (cfg_.fifo) at = last_delivery_ns_;
    else ++stats_.reordered;
  }
  last_delivery_ns_ = std::max(last_delivery_ns_, at);
  ++stats_.delivered;
  return at;
}

}  // namespace flight::link
