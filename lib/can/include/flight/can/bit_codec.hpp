// DroneCAN (UAVCAN v0) scalar serialisation. A value of n bits is laid out as its little-endian
// bytes, the last partial byte shifted up to its most significant bits, and the result copied
// into the payload as a bit stream that fills each byte from its most significant bit. So a
// field that is a whole number of bytes appears little-endian, and a 14-bit field spans byte
// boundaries in a way no plain shift expresses: hence a writer and a reader instead of masks.
#pragma once
#include <cstddef>
#include <cstdint>

namespace flight::can {

class BitWriter {
 public:
  // buf must hold cap_bytes bytes; they are cleared.
  BitWriter(uint8_t* buf, size_t cap_bytes);
  // Returns false (and writes nothing) when the field does not fit.
  bool put_unsigned(uint64_t value, unsigned bits);
  bool put_signed(int64_t value, unsigned bits);
  size_t bits() const { return bit_; }
  size_t bytes() const { return (bit_ + 7) / 8; }

 private:
  uint8_t* buf_;
  size_t cap_bits_;
  size_t bit_ = 0;
};

class BitReader {
 public:
  BitReader(const uint8_t* buf, size_t len_bytes) : buf_(buf), len_bits_(len_bytes * 8) {}
  // Returns false when the field runs past the end of the payload.
  bool get_unsigned(unsigned bits, uint64_t& value);
  bool get_signed(unsigned bits, int64_t& value);
  size_t remaining_bits() const { return len_bits_ - bit_; }

 private:
  const uint8_t* buf_;
  size_t len_bits_;
  size_t bit_ = 0;
};

// IEEE 754 binary16, which DroneCAN uses for voltages, currents and temperatures.
// Round to nearest even; values beyond the range become infinity, NaN stays NaN.
uint16_t float_to_half(float f);
float half_to_float(uint16_t h);

}  // namespace flight::can
