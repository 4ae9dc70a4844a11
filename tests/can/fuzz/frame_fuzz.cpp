// libFuzzer target: arbitrary bytes become a sequence of CAN frames (with arbitrary IDs, lengths,
// tail bytes and arrival times) fed to a reassembler subscribed to every type we read, and every
// transfer it completes goes through the message decoders. The sanitizers catch out-of-bounds
// access and undefined behaviour; the reassembler's fixed buffers bound memory; any hang shows
// as a libFuzzer timeout.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "flight/can/bit_codec.hpp"
#include "flight/can/messages.hpp"
#include "flight/can/transfer.hpp"

using namespace flight::can;
namespace dc = flight::can::dronecan;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Reassembler rx({dc::kRawCommand, dc::kEscStatus, dc::kNodeStatus}, 50'000'000);
  int64_t now = 0;
  // Each frame: id (4 bytes), flags/length (1), time step (1), then up to 8 data bytes.
  while (size >= 6) {
    CanFrame f;
    std::memcpy(&f.id, data, 4);
    f.extended = (data[4] & 0x80) == 0;
    f.id &= f.extended ? 0x1FFFFFFFu : 0x7FFu;
    // Bias toward the subscribed types so that the fuzzer reaches the reassembly paths.
    if (data[4] & 0x40) {
      static const uint16_t types[] = {dc::kRawCommand.id, dc::kEscStatus.id, dc::kNodeStatus.id};
      f.id = make_message_id(static_cast<uint8_t>(f.id >> 24), types[(data[4] >> 4) % 3], static_cast<uint8_t>(f.id));
    }
    f.len = static_cast<uint8_t>(data[4] & 0x0F);  // 0..15: lengths over 8 must be refused
    now += static_cast<int64_t>(data[5]) * 1'000'000;
    data += 6;
    size -= 6;
    const size_t n = f.len > 8 ? 8 : f.len;
    const size_t take = n < size ? n : size;
    std::memcpy(f.data.data(), data, take);
    data += take;
    size -= take;
    Transfer t;
    if (!rx.accept(f, now, t)) continue;
    if (t.len > kMaxTransferPayload) __builtin_trap();
    dc::RawCommand rc;
    dc::EscStatus es;
    dc::NodeStatus ns;
    if (t.type_id == dc::kRawCommand.id) {
      if (dc::decode(t.payload, t.len, rc) && rc.count > dc::kMaxEscs) __builtin_trap();
    } else if (t.type_id == dc::kEscStatus.id) {
      dc::decode(t.payload, t.len, es);
    } else {
      dc::decode(t.payload, t.len, ns);
    }
    // Whatever decoded encodes again without overrunning its buffer.
    uint8_t out[64];
    dc::encode(rc, out);
    dc::encode(es, out);
    dc::encode(ns, out);
  }
  return 0;
}
