// One classic CAN frame, independent of the socket API so that the codec and the transfer layer
// can be tested (and fuzzed) without a kernel that has CAN.
#pragma once
#include <array>
#include <cstdint>

namespace flight::can {

struct CanFrame {
  uint32_t id = 0;         // 29-bit identifier when extended, 11-bit otherwise
  bool extended = true;    // DroneCAN uses only extended frames; others are ignored on receive
  uint8_t len = 0;         // 0..8
  std::array<uint8_t, 8> data{};
  int64_t stamp_ns = 0;    // CLOCK_MONOTONIC at reception (0 on frames being sent)
};

}  // namespace flight::can
