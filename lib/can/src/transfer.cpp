#include "flight/can/transfer.hpp"

#include <algorithm>
#include <cstring>

#include "flight/can/crc16.hpp"

namespace flight::can {

uint32_t make_message_id(uint8_t priority, uint16_t type_id, uint8_t source) {
  return (static_cast<uint32_t>(priority & 0x1Fu) << 24) | (static_cast<uint32_t>(type_id) << 8) |
         static_cast<uint32_t>(source & 0x7Fu);
}

MessageId parse_id(uint32_t id) {
  MessageId m;
  m.priority = static_cast<uint8_t>((id >> 24) & 0x1Fu);
  m.type_id = static_cast<uint16_t>((id >> 8) & 0xFFFFu);
  m.service = ((id >> 7) & 1u) != 0;
  m.source = static_cast<uint8_t>(id & 0x7Fu);
  return m;
}

size_t encode_transfer(uint8_t priority, const dronecan::DataType& type, uint8_t source, uint8_t transfer_id,
                       const uint8_t* payload, size_t len, CanFrame* out) {
  if (len > kMaxTransferPayload) return 0;
  const uint32_t id = make_message_id(priority, type.id, source);
  const uint8_t tid = transfer_id & kTailTransferIdMask;
  if (len <= 7) {
    CanFrame& f = out[0];
    f = CanFrame{};
    f.id = id;
    if (len) std::memcpy(f.data.data(), payload, len);
    f.data[len] = static_cast<uint8_t>(kTailStart | kTailEnd | tid);
    f.len = static_cast<uint8_t>(len + 1);
    return 1;
  }
  const uint16_t crc = transfer_crc(type.signature, payload, len);
  // The stream the frames carry: the CRC, then the payload.
  const size_t total = len + 2;
  size_t n = 0;
  bool toggle = false;
  for (size_t pos = 0; pos < total; ++n) {
    CanFrame& f = out[n];
    f = CanFrame{};
    f.id = id;
    const size_t chunk = std::min<size_t>(7, total - pos);
    for (size_t i = 0; i < chunk; ++i, ++pos) {
      const size_t k = pos;
      f.data[i] = k == 0 ? static_cast<uint8_t>(crc & 0xFF) : k == 1 ? static_cast<uint8_t>(crc >> 8) : payload[k - 2];
    }
    uint8_t tail = tid;
    if (n == 0) tail |= kTailStart;
    if (pos == total) tail |= kTailEnd;
    if (toggle) tail |= kTailToggle;
    f.data[chunk] = tail;
    f.len = static_cast<uint8_t>(chunk + 1);
    toggle = !toggle;
  }
  return n;
}

Reassembler::Reassembler(std::vector<dronecan::DataType> subscriptions, int64_t timeout_ns)
    : subs_(std::move(subscriptions)), sessions_(subs_.size() * 128), timeout_ns_(timeout_ns) {
  size_t total = 0;
  for (const auto& s : subs_) {
    for (int n = 0; n < 128; ++n) {
      buffer_offset_.push_back(total);
      total += std::min(s.max_payload, kMaxTransferPayload);
    }
  }
  buffers_.assign(total, 0);
}

bool Reassembler::accept(const CanFrame& f, int64_t now_ns, Transfer& t) {
  ++counters_.frames;
  if (!f.extended) { ++counters_.ignored; return false; }
  if (f.len == 0 || f.len > 8) { ++counters_.malformed; return false; }
  const MessageId id = parse_id(f.id);
  if (id.service) { ++counters_.ignored; return false; }
  size_t sub = 0;
  while (sub < subs_.size() && subs_[sub].id != id.type_id) ++sub;
  if (sub == subs_.size()) { ++counters_.ignored; return false; }
  const dronecan::DataType& type = subs_[sub];
  const size_t max_payload = std::min(type.max_payload, kMaxTransferPayload);

  const uint8_t tail = f.data[f.len - 1];
  const bool start = tail & kTailStart, end = tail & kTailEnd, toggle = tail & kTailToggle;
  const uint8_t tid = tail & kTailTransferIdMask;
  const size_t idx = sub * 128 + id.source;
  Session& s = sessions_[idx];
  uint8_t* buf = buffers_.data() + buffer_offset_[idx];
  const uint8_t* data = f.data.data();
  const size_t n = f.len - 1u;  // bytes before the tail byte

  if (start) {
    if (s.active) { ++counters_.interrupted; s.active = false; }
    if (toggle) { ++counters_.bad_toggle; return false; }
    if (end) {
      if (n > max_payload) { ++counters_.too_long; return false; }
      std::memcpy(buf, data, n);
      t = Transfer{type.id, id.source, id.priority, tid, now_ns, buf, n};
      ++counters_.transfers;
      return true;
    }
    if (f.len != 8) { ++counters_.malformed; return false; }
    s.active = true;
    s.transfer_id = tid;
    s.toggle = true;
    s.crc = static_cast<uint16_t>(data[0] | (data[1] << 8));
    s.first_ns = s.last_ns = now_ns;
    s.len = n - 2;
    if (s.len > max_payload) { ++counters_.too_long; s.active = false; return false; }
    std::memcpy(buf, data + 2, s.len);
    return false;
  }
  if (!s.active) { ++counters_.missing_start; return false; }
  if (now_ns - s.last_ns > timeout_ns_) { ++counters_.timeouts; s.active = false; return false; }
  if (tid != s.transfer_id) { ++counters_.bad_transfer_id; s.active = false; return false; }
  if (toggle != s.toggle) { ++counters_.bad_toggle; s.active = false; return false; }
  if (!end && f.len != 8) { ++counters_.malformed; s.active = false; return false; }
  if (s.len + n > max_payload) { ++counters_.too_long; s.active = false; return false; }
  std::memcpy(buf + s.len, data, n);
  s.len += n;
  s.toggle = !s.toggle;
  s.last_ns = now_ns;
  if (!end) return false;
  s.active = false;
  if (transfer_crc(type.signature, buf, s.len) != s.crc) { ++counters_.bad_crc; return false; }
  t = Transfer{type.id, id.source, id.priority, s.transfer_id, s.first_ns, buf, s.len};
  ++counters_.transfers;
  return true;
}

}  // namespace flight::can
