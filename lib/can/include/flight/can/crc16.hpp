// The transfer CRC of a multi-frame DroneCAN transfer: CRC-16-CCITT-FALSE (polynomial 0x1021,
// initial 0xFFFF, no reflection, no final xor) over the data type signature (8 bytes, least
// significant first) and then the payload. Seeding with the signature makes two nodes that
// disagree on a type's definition fail the CRC instead of misreading each other.
#pragma once
#include <cstddef>
#include <cstdint>

namespace flight::can {

uint16_t crc16_ccitt_false(uint16_t crc, const uint8_t* data, size_t len);
uint16_t transfer_crc(uint64_t data_type_signature, const uint8_t* payload, size_t len);

}  // namespace flight::can
