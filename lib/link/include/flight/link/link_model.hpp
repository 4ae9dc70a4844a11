// What a link does to the samples sent over it: a delay (constant plus an exponential part,
// seed 001's network: mean 30 ms), losses (independent, Bernoulli, or in bursts, Gilbert-Elliott),
// reordering when delays differ (unless the link is FIFO), and a range: seed 004's link budget
// P_r = P_s / d^a (eq. 15), in dB P_r = P_s - 10 a log10(d / 1 m); below the receiver's sensitivity
// nothing arrives. With a = 4, 18 dBm and -100 dBm the range is 10^(118/40) = 891 m. An outage
// (from start_s to end_s after the first sample) loses everything: a camera or a radio that fails.
// Seeded, so that a flight with a lossy link is reproducible in lockstep.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>

namespace YAML { class Node; }

namespace flight::link {

struct LinkConfig {
  double latency_s = 0.0;           // constant part of the delay
  double latency_exp_mean_s = 0.0;  // mean of the exponential part (0: none)
  double loss = 0.0;                // independent loss probability per sample
  bool fifo = true;                 // samples keep their order (a later one waits for an earlier one)
  struct GilbertElliott {
    bool enabled = false;
    double p_good_to_bad = 0.0, p_bad_to_good = 1.0;  // per sample
    double loss_good = 0.0, loss_bad = 1.0;
  } burst;
  struct Range {
    bool enabled = false;
    double tx_power_dbm = 18.0, sensitivity_dbm = -100.0, path_loss_exponent = 4.0;
    std::array<double, 3> station_m{0, 0, 0};
  } range;
  struct Outage {
    bool enabled = false;
    double start_s = 0.0, end_s = 1e9;  // seconds after the first sample sent
  } outage;
};

// Parses a `link:` mapping (every key optional, unknown keys refused). "" or why not.
std::string parse_link_config(const YAML::Node& n, LinkConfig& out);
std::string load_link_config(const std::string& path, LinkConfig& out);

struct LinkStats {
  uint64_t sent = 0, delivered = 0, lost_random = 0, lost_burst = 0, lost_range = 0, lost_outage = 0, reordered = 0;
  uint64_t lost() const { return lost_random + lost_burst + lost_range + lost_outage; }
};

class LinkModel {
 public:
  LinkModel(LinkConfig cfg, uint64_t seed);
  // A sample sent at t_ns while the vehicle is at vehicle_m: its delivery time, or nothing.
  std::optional<uint64_t> transmit(uint64_t t_ns, const std::array<double, 3>& vehicle_m);
  const LinkStats& stats() const { return stats_; }
  const LinkConfig& config() const { return cfg_; }

  static double received_power_dbm(const LinkConfig::Range& r, double distance_m);
  static double max_range_m(const LinkConfig::Range& r);
  // Long-run loss of the Gilbert-Elliott chain: pi_bad loss_bad + pi_good loss_good.
  static double stationary_burst_loss(const LinkConfig::GilbertElliott& g);

 private:
  LinkConfig cfg_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  bool bad_ = false;
  uint64_t last_delivery_ns_ = 0;
  std::optional<uint64_t> first_ns_;
  LinkStats stats_;
};

}  // namespace flight::link
