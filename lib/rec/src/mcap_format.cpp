#include "flight/rec/mcap_format.hpp"

#include <zlib.h>

namespace flight::rec {

uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc) {
  // zlib takes uInt lengths; feed large buffers in pieces.
  uLong c = crc;
  while (n > 0) {
    const size_t k = n > (1u << 30) ? (1u << 30) : n;
    c = ::crc32(c, data, static_cast<uInt>(k));
    data += k;
    n -= k;
  }
  return static_cast<uint32_t>(c);
}

void Out::map(const StringMap& m) {
  Out body;
  for (const auto& [k, v] : m) {
    body.str(k);
    body.str(v);
  }
  u32(static_cast<uint32_t>(body.b.size()));
  bytes(body.b.data(), body.b.size());
}

StringMap In::map() {
  StringMap m;
  const uint32_t len = u32();
  if (!need(len)) return m;
  const size_t end = pos + len;
  while (ok && pos < end) {
    std::string k = str();
    std::string v = str();
    if (pos > end) ok = false;
    if (ok) m.emplace(std::move(k), std::move(v));
  }
  return m;
}

}  // namespace flight::rec
