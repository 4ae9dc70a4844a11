#pragma once
// MCAP record opcodes and the little-endian primitives shared by the writer and the reader
// (https://mcap.dev/spec). Every integer in an MCAP file is little-endian.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace flight::rec {

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Op : uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

using StringMap = std::map<std::string, std::string>;

uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc = 0);

// Appends to a byte buffer.
struct Out {
  std::vector<uint8_t> b;
  void u8(uint8_t v) { b.push_back(v); }
  void u16(uint16_t v) { le(v, 2); }
  void u32(uint32_t v) { le(v, 4); }
  void u64(uint64_t v) { le(v, 8); }
  void bytes(const void* p, size_t n) {
    const auto* c = static_cast<const uint8_t*>(p);
    b.insert(b.end(), c, c + n);
  }
  void str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  void map(const StringMap& m);
  // Writes a record header whose length is patched by end_record().
  size_t begin_record(Op op) {
    u8(static_cast<uint8_t>(op));
    const size_t at = b.size();
    u64(0);
    return at;
  }
  void end_record(size_t at) { put64(at, b.size() - at - 8); }
  void put64(size_t at, uint64_t v) {
    for (int i = 0; i < 8; ++i) b[at + static_cast<size_t>(i)] = static_cast<uint8_t>(v >> (8 * i));
  }

 private:
  void le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
};

// Reads from a byte range; every read checks the bounds and sets ok = false instead of overrunning.
struct In {
  const uint8_t* p;
  size_t n;
  size_t pos = 0;
  bool ok = true;
  In(const uint8_t* data, size_t size) : p(data), n(size) {}
  [[nodiscard]] size_t left() const { return n - pos; }
  bool need(size_t k) {
    if (!ok || left() < k) ok = false;
    return ok;
  }
  uint64_t le(int k) {
    if (!need(static_cast<size_t>(k))) return 0;
    uint64_t v = 0;
    for (int i = 0; i < k; ++i) v |= static_cast<uint64_t>(p[pos + static_cast<size_t>(i)]) << (8 * i);
    pos += static_cast<size_t>(k);
    return v;
  }
  uint8_t u8() { return static_cast<uint8_t>(le(1)); }
  uint16_t u16() { return static_cast<uint16_t>(le(2)); }
  uint32_t u32() { return static_cast<uint32_t>(le(4)); }
  uint64_t u64() { return le(8); }
  std::string str() {
    const uint32_t k = u32();
    if (!need(k)) return {};
    std::string s(reinterpret_cast<const char*>(p + pos), k);
    pos += k;
    return s;
  }
  StringMap map();
};

}  // namespace flight::rec
