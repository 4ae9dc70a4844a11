#include "flight/can/bit_codec.hpp"

#include <cstring>

namespace flight::can {

namespace {
uint64_t low_bits(uint64_t v, unsigned bits) { return bits >= 64 ? v : (v & ((uint64_t{1} << bits) - 1)); }
}  // namespace

BitWriter::BitWriter(uint8_t* buf, size_t cap_bytes) : buf_(buf), cap_bits_(cap_bytes * 8) {
  std::memset(buf_, 0, cap_bytes);
}

bool BitWriter::put_unsigned(uint64_t value, unsigned bits) {
  if (bits == 0 || bits > 64 || bit_ + bits > cap_bits_) return false;
  value = low_bits(value, bits);
  uint8_t le[8];
  for (unsigned i = 0; i < 8; ++i) le[i] = static_cast<uint8_t>(value >> (8 * i));
  if (bits % 8 != 0) le[bits / 8] = static_cast<uint8_t>(le[bits / 8] << (8 - bits % 8));
  for (unsigned j = 0; j < bits; ++j, ++bit_) {
    const unsigned b = (le[j / 8] >> (7 - j % 8)) & 1u;
    buf_[bit_ / 8] = static_cast<uint8_t>(buf_[bit_ / 8] | (b << (7 - bit_ % 8)));
  }
  return true;
}

bool BitWriter::put_signed(int64_t value, unsigned bits) {
  return put_unsigned(static_cast<uint64_t>(value), bits);
}

bool BitReader::get_unsigned(unsigned bits, uint64_t& value) {
  if (bits == 0 || bits > 64 || bits > len_bits_ - bit_) return false;
  uint8_t le[8] = {};
  for (unsigned j = 0; j < bits; ++j, ++bit_) {
    const unsigned b = (buf_[bit_ / 8] >> (7 - bit_ % 8)) & 1u;
    le[j / 8] = static_cast<uint8_t>(le[j / 8] | (b << (7 - j % 8)));
  }
  if (bits % 8 != 0) le[bits / 8] = static_cast<uint8_t>(le[bits / 8] >> (8 - bits % 8));
  value = 0;
  for (unsigned i = 0; i < 8; ++i) value |= static_cast<uint64_t>(le[i]) << (8 * i);
  return true;
}

bool BitReader::get_signed(unsigned bits, int64_t& value) {
  uint64_t u = 0;
  if (!get_unsigned(bits, u)) return false;
  if (bits < 64 && (u >> (bits - 1)) & 1u) u |= ~uint64_t{0} << bits;  // sign-extend
  value = static_cast<int64_t>(u);
  return true;
}

uint16_t float_to_half(float f) {
  uint32_t x;
  std::memcpy(&x, &f, sizeof x);
  const uint16_t sign = static_cast<uint16_t>((x >> 16) & 0x8000u);
  const uint32_t exp = (x >> 23) & 0xFFu;
  uint32_t mant = x & 0x7FFFFFu;
  if (exp == 0xFF) return static_cast<uint16_t>(sign | 0x7C00u | (mant ? 0x200u : 0u));  // inf, NaN
  const int e = static_cast<int>(exp) - 127 + 15;
  if (e >= 31) return static_cast<uint16_t>(sign | 0x7C00u);  // overflow: infinity
  if (e <= 0) {
    // Subnormal half (or zero): shift the full mantissa into place with rounding.
    if (e < -10) return sign;
    mant |= 0x800000u;
    const unsigned shift = static_cast<unsigned>(14 - e);
    uint32_t h = mant >> shift;
    const uint32_t rem = mant & ((1u << shift) - 1), half = 1u << (shift - 1);
    if (rem > half || (rem == half && (h & 1u))) ++h;
    return static_cast<uint16_t>(sign | h);
  }
  uint32_t h = (static_cast<uint32_t>(e) << 10) | (mant >> 13);
  const uint32_t rem = mant & 0x1FFFu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) ++h;  // a carry into the exponent is right
  if (h >= 0x7C00u) return static_cast<uint16_t>(sign | 0x7C00u);
  return static_cast<uint16_t>(sign | h);
}

float half_to_float(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exp = (h >> 10) & 0x1Fu;
  uint32_t mant = h & 0x3FFu;
  uint32_t x;
  if (exp == 0x1F) {
    x = sign | 0x7F800000u | (mant << 13);
  } else if (exp == 0) {
    if (mant == 0) {
      x = sign;
    } else {  // subnormal: normalise
      int e = -1;
      do { ++e; mant <<= 1; } while (!(mant & 0x400u));
      x = sign | (static_cast<uint32_t>(127 - 15 - e) << 23) | ((mant & 0x3FFu) << 13);
    }
  } else {
    x = sign | ((exp - 15 + 127) << 23) | (mant << 13);
  }
  float f;
  std::memcpy(&f, &x, sizeof f);
  return f;
}

}  // namespace flight::can
