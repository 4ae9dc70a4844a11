// How many bits a frame occupies on the wire, exactly: the frame is laid out field by field with
// its real CRC-15, and the stuff bits the controller inserts after five equal bits are counted.
// Bus load is then a sum over the frames actually sent, not a worst-case estimate.
#pragma once
#include <cstdint>

#include "flight/can/frame.hpp"

namespace flight::can {

// Bits from start-of-frame to the end of the interframe space (3 bits), stuff bits included.
int frame_bits_on_wire(const CanFrame& f);
// Without stuff bits (the minimum) and with the most stuff bits a frame of this length can have.
int frame_bits_unstuffed(const CanFrame& f);
int frame_bits_worst_case(const CanFrame& f);

}  // namespace flight::can
