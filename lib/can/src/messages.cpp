#include "flight/can/messages.hpp"

#include <algorithm>

#include "flight/can/bit_codec.hpp"

namespace flight::can::dronecan {

size_t encode(const RawCommand& m, uint8_t* buf) {
  if (m.count > kMaxEscs) return 0;
  BitWriter w(buf, kRawCommand.max_payload);
  for (size_t i = 0; i < m.count; ++i) {
    const int v = std::clamp<int>(m.cmd[i], kRawCommandMin, kRawCommandMax);
    w.put_signed(v, 14);
  }
  return w.bytes();
}

bool decode(const uint8_t* payload, size_t len, RawCommand& m) {
  if (len > kRawCommand.max_payload) return false;
  // Tail array: as many 14-bit elements as the payload holds; the padding is under 8 bits.
  BitReader r(payload, len);
  m = RawCommand{};
  while (r.remaining_bits() >= 14 && m.count < kMaxEscs) {
    int64_t v = 0;
    r.get_signed(14, v);
    m.cmd[m.count++] = static_cast<int16_t>(v);
  }
  return true;
}

size_t encode(const EscStatus& m, uint8_t* buf) {
  BitWriter w(buf, kEscStatus.max_payload);
  w.put_unsigned(m.error_count, 32);
  w.put_unsigned(float_to_half(m.voltage_v), 16);
  w.put_unsigned(float_to_half(m.current_a), 16);
  w.put_unsigned(float_to_half(m.temperature_k), 16);
  w.put_signed(std::clamp<int32_t>(m.rpm, -131072, 131071), 18);
  w.put_unsigned(std::min<uint8_t>(m.power_rating_pct, 127), 7);
  if (m.esc_index > 31) return 0;
  w.put_unsigned(m.esc_index, 5);
  return w.bytes();
}

bool decode(const uint8_t* payload, size_t len, EscStatus& m) {
  if (len < kEscStatus.max_payload) return false;
  BitReader r(payload, len);
  uint64_t u = 0;
  int64_t s = 0;
  r.get_unsigned(32, u); m.error_count = static_cast<uint32_t>(u);
  r.get_unsigned(16, u); m.voltage_v = half_to_float(static_cast<uint16_t>(u));
  r.get_unsigned(16, u); m.current_a = half_to_float(static_cast<uint16_t>(u));
  r.get_unsigned(16, u); m.temperature_k = half_to_float(static_cast<uint16_t>(u));
  r.get_signed(18, s); m.rpm = static_cast<int32_t>(s);
  r.get_unsigned(7, u); m.power_rating_pct = static_cast<uint8_t>(u);
  r.get_unsigned(5, u); m.esc_index = static_cast<uint8_t>(u);
  return true;
}

size_t encode(const NodeStatus& m, uint8_t* buf) {
  BitWriter w(buf, kNodeStatus.max_payload);
  w.put_unsigned(m.uptime_s, 32);
  w.put_unsigned(static_cast<uint8_t>(m.health), 2);
  w.put_unsigned(static_cast<uint8_t>(m.mode), 3);
  w.put_unsigned(m.sub_mode, 3);
  w.put_unsigned(m.vendor_status, 16);
  return w.bytes();
}

bool decode(const uint8_t* payload, size_t len, NodeStatus& m) {
  if (len < kNodeStatus.max_payload) return false;
  BitReader r(payload, len);
  uint64_t u = 0;
  r.get_unsigned(32, u); m.uptime_s = static_cast<uint32_t>(u);
  r.get_unsigned(2, u); m.health = static_cast<Health>(u);
  r.get_unsigned(3, u); m.mode = static_cast<Mode>(u);
  r.get_unsigned(3, u); m.sub_mode = static_cast<uint8_t>(u);
  r.get_unsigned(16, u); m.vendor_status = static_cast<uint16_t>(u);
  return true;
}

}  // namespace flight::can::dronecan
