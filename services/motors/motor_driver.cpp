#include "motor_driver.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace flight::motors {

namespace dc = can::dronecan;

namespace {
constexpr double kRpmToRadps = 2.0 * M_PI / 60.0;
constexpr uint8_t kNodeStatusPriority = 24;
constexpr int64_t kNodeStatusPeriodNs = 1'000'000'000;
int64_t seconds_ns(double s) { return static_cast<int64_t>(s * 1e9); }
}  // namespace

MotorDriver::MotorDriver(MotorDriverConfig cfg, can::CanPort& port, int64_t start_ns)
    : cfg_(std::move(cfg)), port_(port), rx_({dc::kEscStatus, dc::kNodeStatus}), start_ns_(start_ns) {
  cfg_.esc_count = std::clamp(cfg_.esc_count, 1, kMaxMotors);
}

void MotorDriver::send_raw(const std::array<int, kMaxMotors>& raw, int count) {
  dc::RawCommand m;
  m.count = static_cast<uint8_t>(count);
  for (int i = 0; i < count; ++i) m.cmd[i] = static_cast<int16_t>(raw[i]);
  uint8_t payload[dc::kRawCommand.max_payload];
  const size_t len = dc::encode(m, payload);
  can::CanFrame frames[can::kMaxFramesPerTransfer];
  const size_t n = can::encode_transfer(cfg_.priority, dc::kRawCommand, cfg_.node_id, raw_tid_.next(), payload, len, frames);
  bool ok = true;
  for (size_t i = 0; i < n; ++i) ok = port_.send(frames[i]) && ok;
  if (!ok) {
    ++stats_.send_errors;
    faults_ |= kFaultSendError;
  } else {
    faults_ &= ~kFaultSendError;
  }
}

void MotorDriver::on_command(const MotorCommand& c, int64_t now_ns) {
  ++stats_.commands;
  had_command_ = true;
  last_command_ns_ = now_ns;
  if (faults_ & kFaultCommandTimeout) faults_ &= ~kFaultCommandTimeout;
  std::array<int, kMaxMotors> raw{};
  const double max = cfg_.calibration.max_speed();
  for (int i = 0; i < cfg_.esc_count; ++i) {
    if (!c.armed || i >= c.count) continue;  // disarmed, or a rotor the command does not drive: 0
    double w = c.rotor_speed_radps[i];
    if (!std::isfinite(w)) {
      ++stats_.non_finite;
      continue;
    }
    if (w < 0 || w > max) {
      ++stats_.clamped;
      w = std::clamp(w, 0.0, max);
    }
    raw[i] = std::clamp(cfg_.calibration.to_raw(w), 0, dc::kRawCommandMax);
  }
  send_raw(raw, cfg_.esc_count);
  ++(c.armed ? stats_.raw_commands_sent : stats_.zero_commands_sent);
}

bool MotorDriver::on_step_command(const MotorCommand& c, uint64_t step, int64_t sim_ns) {
  if (have_step_ && step <= last_step_) {
    ++stats_.repeated_steps;
    return false;
  }
  // The simulator waits for each step's RawCommand, so a step that never came here is a broken
  // lockstep: counted, and the simulator names it when the count of transfers stops matching.
  const uint64_t expected = have_step_ ? last_step_ + 1 : 0;
  if (step > expected) stats_.skipped_steps += step - expected;
  const bool late = had_command_ && sim_ns - last_command_ns_ > seconds_ns(cfg_.command_timeout_s);
  have_step_ = true;
  last_step_ = step;
  ++stats_.steps;
  on_command(c, sim_ns);
  if (late) {
    ++stats_.timeouts;
    faults_ |= kFaultCommandTimeout;  // until the next command comes in time
  }
  return true;
}

void MotorDriver::on_frame(const can::CanFrame& f, int64_t now_ns) {
  can::Transfer t;
  if (!rx_.accept(f, now_ns, t)) return;
  if (t.type_id == dc::kEscStatus.id) {
    dc::EscStatus s;
    if (!dc::decode(t.payload, t.len, s) || s.esc_index >= cfg_.esc_count || !std::isfinite(s.voltage_v) ||
        !std::isfinite(s.current_a) || !std::isfinite(s.temperature_k)) {
      ++stats_.status_rejected;
      return;
    }
    ++stats_.status_received;
    EscFeedback& e = escs_[s.esc_index];
    if (e.seen && s.error_count > e.error_count) faults_ |= kFaultEscError;
    e.seen = true;
    e.status_ns = now_ns;
    e.node_id = t.source;
    e.rotor_speed_radps = s.rpm * kRpmToRadps;
    e.voltage_v = s.voltage_v;
    e.current_a = s.current_a;
    e.temperature_k = s.temperature_k;
    e.error_count = s.error_count;
  } else if (t.type_id == dc::kNodeStatus.id) {
    dc::NodeStatus s;
    if (!dc::decode(t.payload, t.len, s)) return;
    ++stats_.node_status_received;
    for (int i = 0; i < cfg_.esc_count; ++i)
      if (escs_[i].seen && escs_[i].node_id == t.source) escs_[i].node_status_ns = now_ns;
  }
}

void MotorDriver::send_node_status(int64_t now_ns) {
  dc::NodeStatus s;
  s.uptime_s = static_cast<uint32_t>((now_ns - start_ns_) / 1'000'000'000);
  s.health = faults_ ? dc::Health::warning : dc::Health::ok;
  s.mode = dc::Mode::operational;
  uint8_t payload[dc::kNodeStatus.max_payload];
  const size_t len = dc::encode(s, payload);
  can::CanFrame frames[can::kMaxFramesPerTransfer];
  const size_t n = can::encode_transfer(kNodeStatusPriority, dc::kNodeStatus, cfg_.node_id, node_tid_.next(), payload, len, frames);
  for (size_t i = 0; i < n; ++i) port_.send(frames[i]);
}

void MotorDriver::tick(int64_t now_ns) {
  if (!node_status_sent_ || now_ns - last_node_status_ns_ >= kNodeStatusPeriodNs) {
    node_status_sent_ = true;
    last_node_status_ns_ = now_ns;
    send_node_status(now_ns);
  }
  // Lockstep: the timeout is judged per command in simulated time (on_step_command), and no
  // RawCommand may go out that does not answer a step.
  if (cfg_.lockstep) {
    update_liveness(now_ns);
    return;
  }
  // Command timeout: counted from the last command, or from start when none came yet.
  const int64_t since = now_ns - (had_command_ ? last_command_ns_ : start_ns_);
  if (since > seconds_ns(cfg_.command_timeout_s)) {
    if (!(faults_ & kFaultCommandTimeout) && had_command_) ++stats_.timeouts;
    if (had_command_) faults_ |= kFaultCommandTimeout;
    if (now_ns - last_zero_ns_ >= seconds_ns(cfg_.zero_period_s)) {
      last_zero_ns_ = now_ns;
      send_raw({}, cfg_.esc_count);
      ++stats_.zero_commands_sent;
    }
  }
  update_liveness(now_ns);
}

void MotorDriver::update_liveness(int64_t now_ns) {
  const bool grace = now_ns - start_ns_ < seconds_ns(cfg_.startup_grace_s);
  bool silent = false;
  for (int i = 0; i < cfg_.esc_count; ++i) {
    EscFeedback& e = escs_[i];
    const bool status_fresh = e.seen && now_ns - e.status_ns <= seconds_ns(cfg_.status_timeout_s);
    // NodeStatus: only judged once the node was identified by a Status and has sent one.
    const bool node_fresh = e.node_status_ns == 0 ? now_ns - e.status_ns <= seconds_ns(cfg_.node_offline_s)
                                                  : now_ns - e.node_status_ns <= seconds_ns(cfg_.node_offline_s);
    e.online = status_fresh && node_fresh;
    if (!e.online && !grace) silent = true;
  }
  if (silent) faults_ |= kFaultEscSilent; else faults_ &= ~kFaultEscSilent;
}

uint32_t MotorDriver::online_mask() const {
  uint32_t m = 0;
  for (int i = 0; i < cfg_.esc_count; ++i)
    if (escs_[i].online) m |= 1u << i;
  return m;
}

std::string MotorDriver::take_fault_changes() {
  std::string out;
  auto line = [&](const std::string& s) { out += (out.empty() ? "" : "\n") + s; };
  const uint32_t changed = faults_ ^ reported_faults_;
  if (changed & kFaultCommandTimeout)
    line(faults_ & kFaultCommandTimeout
             ? fmt::format("no ActuatorCommand for {:.0f} ms: every ESC commanded to stop", cfg_.command_timeout_s * 1e3)
             : std::string("ActuatorCommand back: the ESCs follow it again"));
  if (changed & kFaultSendError)
    line(faults_ & kFaultSendError ? std::string("cannot send on the CAN bus (see the send errors)") : std::string("CAN sends succeed again"));
  if (changed & kFaultEscError && faults_ & kFaultEscError) line("an ESC reports errors (its error count grew)");
  const uint32_t online = online_mask();
  if (online != reported_online_ || (changed & kFaultEscSilent)) {
    for (int i = 0; i < cfg_.esc_count; ++i) {
      const bool was = reported_online_ & (1u << i), is = online & (1u << i);
      if (was != is) line(fmt::format("ESC {} (node {}) {}", i, escs_[i].node_id, is ? "online" : "silent"));
    }
    if ((faults_ & kFaultEscSilent) && !(reported_faults_ & kFaultEscSilent))
      line(fmt::format("ESC silent: online mask {:#x} of {} ESCs", online, cfg_.esc_count));
    reported_online_ = online;
  }
  reported_faults_ = faults_;
  return out;
}

}  // namespace flight::motors
