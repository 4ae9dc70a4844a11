#include "flight/can/crc16.hpp"

namespace flight::can {

uint16_t crc16_ccitt_false(uint16_t crc, const uint8_t* data, size_t len) {
  for (size_t i = 0; i < len; ++i) {
    crc = static_cast<uint16_t>(crc ^ (static_cast<uint16_t>(data[i]) << 8));
    for (int b = 0; b < 8; ++b) crc = static_cast<uint16_t>((crc & 0x8000u) ? (crc << 1) ^ 0x1021u : crc << 1);
  }
  return crc;
}

uint16_t transfer_crc(uint64_t data_type_signature, const uint8_t* payload, size_t len) {
  uint8_t sig[8];
  for (int i = 0; i < 8; ++i) sig[i] = static_cast<uint8_t>(data_type_signature >> (8 * i));
  return crc16_ccitt_false(crc16_ccitt_false(0xFFFFu, sig, 8), payload, len);
}

}  // namespace flight::can
