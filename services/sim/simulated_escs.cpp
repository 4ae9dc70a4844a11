#include "simulated_escs.hpp"

#include <algorithm>
#include <cmath>

namespace flight::sim {

namespace dc = can::dronecan;

std::vector<uint8_t> consecutive_node_ids(int count, uint8_t first) {
  std::vector<uint8_t> ids;
  for (int i = 0; i < count; ++i) ids.push_back(static_cast<uint8_t>(first + i));
  return ids;
}

SimulatedEscs::SimulatedEscs(SimulatedEscConfig cfg, can::CanPort& port, int64_t start_ns)
    : cfg_(std::move(cfg)), port_(port), rx_({dc::kRawCommand}), start_ns_(start_ns),
      next_status_ns_(start_ns), next_node_status_ns_(start_ns) {
  if (cfg_.node_ids.size() > kMaxEscs) cfg_.node_ids.resize(kMaxEscs);
}

bool SimulatedEscs::on_frame(const can::CanFrame& f, int64_t now_ns, RawCommandTransfer* taken) {
  can::Transfer t;
  if (!rx_.accept(f, now_ns, t) || t.type_id != dc::kRawCommand.id) return false;
  dc::RawCommand m;
  if (!dc::decode(t.payload, t.len, m)) return false;
  ++stats_.raw_commands;
  // A command shorter than the ESC count leaves the ESCs beyond it without a command: stop.
  for (int i = 0; i < count(); ++i) raw_[i] = i < m.count ? m.cmd[i] : 0;
  last_command_ns_ = now_ns;
  if (taken) {
    taken->source = t.source;
    taken->transfer_id = t.transfer_id;
    taken->raw = raw_;
  }
  return true;
}

bool SimulatedEscs::armed(int64_t now_ns) const {
  return last_command_ns_ >= 0 && now_ns - last_command_ns_ <= static_cast<int64_t>(cfg_.command_timeout_s * 1e9) &&
         std::any_of(raw_.begin(), raw_.begin() + count(), [](int r) { return r > 0; });
}

std::array<double, kMaxEscs> SimulatedEscs::commanded(int64_t now_ns) const {
  std::array<double, kMaxEscs> w{};
  if (last_command_ns_ < 0 || now_ns - last_command_ns_ > static_cast<int64_t>(cfg_.command_timeout_s * 1e9)) return w;
  for (int i = 0; i < count(); ++i) w[i] = cfg_.calibration.to_speed(raw_[i]);
  return w;
}

void SimulatedEscs::send(const dc::DataType& type, uint8_t priority, uint8_t node, can::TransferIdCounter& tid,
                         const uint8_t* payload, size_t len) {
  can::CanFrame frames[can::kMaxFramesPerTransfer];
  const size_t n = can::encode_transfer(priority, type, node, tid.next(), payload, len, frames);
  for (size_t i = 0; i < n; ++i)
    if (!port_.send(frames[i])) ++stats_.send_errors;
}

void SimulatedEscs::tick(int64_t now_ns, const std::array<double, kMaxEscs>& rotor) {
  if (cfg_.status_rate_hz > 0 && now_ns >= next_status_ns_) {
    const auto period = static_cast<int64_t>(1e9 / cfg_.status_rate_hz);
    next_status_ns_ = std::max(next_status_ns_ + period, now_ns - period);  // no burst after a stall
    for (int i = 0; i < count(); ++i) {
      dc::EscStatus s;
      const double w = std::max(0.0, rotor[i]);
      s.rpm = static_cast<int32_t>(std::lround(w * 60.0 / (2.0 * M_PI)));
      s.voltage_v = static_cast<float>(cfg_.supply_voltage_v);
      s.current_a = static_cast<float>(cfg_.k_drag * w * w * w / (cfg_.efficiency * cfg_.supply_voltage_v));
      s.temperature_k = 300.0f;
      s.power_rating_pct = static_cast<uint8_t>(std::clamp(100.0 * w / cfg_.calibration.max_speed(), 0.0, 127.0));
      s.esc_index = static_cast<uint8_t>(i);
      uint8_t payload[dc::kEscStatus.max_payload];
      const size_t len = dc::encode(s, payload);
      send(dc::kEscStatus, 16, cfg_.node_ids[i], status_tid_[i], payload, len);
      ++stats_.status_sent;
    }
  }
  if (now_ns >= next_node_status_ns_) {
    next_node_status_ns_ = now_ns + 1'000'000'000;
    for (int i = 0; i < count(); ++i) {
      dc::NodeStatus s;
      s.uptime_s = static_cast<uint32_t>((now_ns - start_ns_) / 1'000'000'000);
      uint8_t payload[dc::kNodeStatus.max_payload];
      const size_t len = dc::encode(s, payload);
      send(dc::kNodeStatus, 24, cfg_.node_ids[i], node_tid_[i], payload, len);
      ++stats_.node_status_sent;
    }
  }
}

}  // namespace flight::sim
