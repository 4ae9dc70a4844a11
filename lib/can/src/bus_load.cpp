#include "flight/can/bus_load.hpp"

#include <vector>

namespace flight::can {

namespace {
// The bits from start-of-frame to the end of the data field: the part the CRC covers.
std::vector<int> header_and_data(const CanFrame& f) {
  std::vector<int> b;
  b.reserve(160);
  auto put = [&](uint32_t v, int n) {
    for (int i = n - 1; i >= 0; --i) b.push_back(static_cast<int>((v >> i) & 1u));
  };
  put(0, 1);  // SOF
  if (f.extended) {
    put(f.id >> 18, 11);  // base identifier
    put(1, 1);            // SRR
    put(1, 1);            // IDE
    put(f.id & 0x3FFFFu, 18);
    put(0, 1);            // RTR
    put(0, 2);            // r1 r0
  } else {
    put(f.id, 11);
    put(0, 1);            // RTR
    put(0, 1);            // IDE
    put(0, 1);            // r0
  }
  put(f.len, 4);
  for (int i = 0; i < f.len && i < 8; ++i) put(f.data[i], 8);
  return b;
}

uint16_t crc15(const std::vector<int>& bits) {
  uint16_t crc = 0;
  for (int bit : bits) {
    const int next = bit ^ ((crc >> 14) & 1);
    crc = static_cast<uint16_t>((crc << 1) & 0x7FFF);
    if (next) crc ^= 0x4599;
  }
  return crc;
}

// SOF .. CRC sequence is stuffed; CRC delimiter, ACK slot and delimiter, EOF (7) and the
// interframe space (3) are not.
constexpr int kTrailerBits = 1 + 2 + 7 + 3;
}  // namespace

int frame_bits_on_wire(const CanFrame& f) {
  std::vector<int> b = header_and_data(f);
  const uint16_t crc = crc15(b);
  for (int i = 14; i >= 0; --i) b.push_back((crc >> i) & 1);
  int stuffed = 0, run = 0, last = -1;
  for (int bit : b) {
    if (bit == last) {
      ++run;
    } else {
      last = bit;
      run = 1;
    }
    if (run == 5) {  // a stuff bit of the opposite value, which itself starts a new run
      ++stuffed;
      last = 1 - last;
      run = 1;
    }
  }
  return static_cast<int>(b.size()) + stuffed + kTrailerBits;
}

int frame_bits_unstuffed(const CanFrame& f) { return static_cast<int>(header_and_data(f).size()) + 15 + kTrailerBits; }

int frame_bits_worst_case(const CanFrame& f) {
  const int stuffed_region = static_cast<int>(header_and_data(f).size()) + 15;
  return stuffed_region + (stuffed_region - 1) / 4 + kTrailerBits;
}

}  // namespace flight::can
