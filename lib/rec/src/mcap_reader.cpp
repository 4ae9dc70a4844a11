#include "flight/rec/mcap_reader.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

#include <lz4frame.h>
#include <zstd.h>

namespace flight::rec {

namespace {
constexpr size_t kFooterRecord = 1 + 8 + 20;
constexpr uint64_t kMaxChunk = 1ull << 31;  // refuse absurd sizes before allocating

std::string at(uint64_t offset) { return "record at offset " + std::to_string(offset) + ": "; }

// One LZ4 frame (or several back to back, which the format allows) into exactly out.size() bytes.
std::string lz4_decompress(const uint8_t* src, size_t n, std::vector<uint8_t>& out) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) return "lz4: no decompression context";
  size_t in_pos = 0, out_pos = 0;
  std::string e;
  while (in_pos < n) {
    size_t dst = out.size() - out_pos, used = n - in_pos;
    const size_t r = LZ4F_decompress(ctx, out.data() + out_pos, &dst, src + in_pos, &used, nullptr);
    if (LZ4F_isError(r)) {
      e = std::string("chunk does not decompress: lz4: ") + LZ4F_getErrorName(r);
      break;
    }
    in_pos += used;
    out_pos += dst;
    if (used == 0 && dst == 0) {  // no progress: the output is full and input remains
      e = "chunk decompresses to more than it claims";
      break;
    }
  }
  LZ4F_freeDecompressionContext(ctx);
  if (e.empty() && out_pos != out.size()) e = "chunk decompresses to a size other than it claims";
  return e;
}
}  // namespace

void McapReader::clear() {
  *this = McapReader();
}

std::string McapReader::open(const std::string& path, const ReadOptions& opts) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return path + ": cannot open";
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) return path + ": read error";
  auto e = parse(bytes, opts);
  return e.empty() ? e : path + ": " + e;
}

std::string McapReader::add_schema(In& in) {
  Schema s;
  s.id = in.u16();
  s.name = in.str();
  s.encoding = in.str();
  s.data = in.str();
  if (!in.ok) return "schema record is cut short";
  if (s.id == 0) return "schema id 0 is reserved";
  auto it = schemas_.find(s.id);
  if (it != schemas_.end() && (it->second.name != s.name || it->second.data != s.data))
    return "schema " + std::to_string(s.id) + " defined twice, differently";
  schemas_[s.id] = std::move(s);
  return {};
}

std::string McapReader::add_channel(In& in) {
  Channel c;
  c.id = in.u16();
  c.schema_id = in.u16();
  c.topic = in.str();
  c.message_encoding = in.str();
  c.metadata = in.map();
  if (!in.ok) return "channel record is cut short";
  if (c.schema_id != 0 && !schemas_.count(c.schema_id))
    return "channel " + std::to_string(c.id) + " names unknown schema " + std::to_string(c.schema_id);
  auto it = channels_.find(c.id);
  if (it != channels_.end() && (it->second.topic != c.topic || it->second.schema_id != c.schema_id))
    return "channel " + std::to_string(c.id) + " defined twice, differently";
  channels_[c.id] = std::move(c);
  return {};
}

std::string McapReader::add_message(In& in, std::vector<Message>& out) {
  Message m;
  m.channel_id = in.u16();
  m.sequence = in.u32();
  m.log_time = in.u64();
  m.publish_time = in.u64();
  if (!in.ok) return "message record is cut short";
  if (!channels_.count(m.channel_id)) return "message on unknown channel " + std::to_string(m.channel_id);
  m.data.assign(in.p + in.pos, in.p + in.n);
  in.pos = in.n;
  out.push_back(std::move(m));
  return {};
}

std::string McapReader::read_chunk(In& in, uint64_t offset, uint64_t length) {
  ChunkInfo ci;
  ci.offset = offset;
  ci.length = length;
  ci.start = in.u64();
  ci.end = in.u64();
  ci.uncompressed = in.u64();
  const uint32_t crc = in.u32();
  ci.compression = in.str();
  ci.compressed = in.u64();
  if (!in.ok || ci.compressed > in.left()) return "chunk header is cut short or its records length runs past the record";
  if (ci.uncompressed > kMaxChunk) return "chunk claims " + std::to_string(ci.uncompressed) + " uncompressed bytes";
  const uint8_t* body = in.p + in.pos;
  std::vector<uint8_t> raw;
  if (ci.compression.empty()) {
    if (ci.compressed != ci.uncompressed) return "uncompressed chunk whose sizes disagree";
    raw.assign(body, body + ci.compressed);
  } else if (ci.compression == "zstd") {
    // Nothing is allocated for a size the frame contradicts: a damaged chunk, or chance bytes a
    // tolerant read tries as one, may claim up to kMaxChunk.
    const unsigned long long framed = ZSTD_getFrameContentSize(body, ci.compressed);
    if (framed == ZSTD_CONTENTSIZE_ERROR) return "chunk does not decompress: not a zstd frame";
    if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != ci.uncompressed) return "chunk decompresses to a size other than it claims";
    raw.resize(ci.uncompressed);
    const size_t n = ZSTD_decompress(raw.data(), raw.size(), body, ci.compressed);
    if (ZSTD_isError(n)) return std::string("chunk does not decompress: ") + ZSTD_getErrorName(n);
    if (n != ci.uncompressed) return "chunk decompresses to a size other than it claims";
  } else if (ci.compression == "lz4") {
    // LZ4 cannot compress more than 255 to 1 (plus a frame's headers).
    if (ci.uncompressed > 255 * ci.compressed + 65536) return "chunk claims more than its lz4 frame can hold";
    raw.resize(ci.uncompressed);
    if (auto e = lz4_decompress(body, ci.compressed, raw); !e.empty()) return e;
  } else {
    return "chunk compression '" + ci.compression + "' is not supported (zstd, lz4 or none)";
  }
  if (crc != 0 && crc32(raw.data(), raw.size()) != crc) return "chunk CRC mismatch";
  std::vector<Message> msgs;
  In r(raw.data(), raw.size());
  while (r.left() > 0) {
    const uint8_t op = r.u8();
    const uint64_t len = r.u64();
    if (!r.ok || len > r.left()) return "a record inside the chunk runs past the chunk's end";
    In body_in(raw.data() + r.pos, static_cast<size_t>(len));
    r.pos += static_cast<size_t>(len);
    std::string e;
    switch (static_cast<Op>(op)) {
      case Op::schema: e = add_schema(body_in); break;
      case Op::channel: e = add_channel(body_in); break;
      case Op::message: e = add_message(body_in, msgs); break;
      default: e = "record opcode " + std::to_string(op) + " may not appear inside a chunk";
    }
    if (!e.empty()) return "in chunk: " + e;
  }
  ci.messages = msgs.size();
  for (auto& m : msgs) messages_.push_back(std::move(m));
  chunks_.push_back(ci);
  return {};
}

size_t McapReader::find_next_record(const std::vector<uint8_t>& f, size_t from, size_t end) {
  for (size_t p = from; p + 9 <= end; ++p) {
    const auto op = static_cast<Op>(f[p]);
    if (op != Op::chunk && op != Op::message_index && op != Op::data_end) continue;
    In h(f.data() + p + 1, 8);
    const uint64_t len = h.u64();
    if (len > end - p - 9) continue;
    if (op == Op::data_end) {
      // Its CRC disagrees with damage already found; where the footer says the data ends is
      // what tells it from four chance bytes.
      if (len == 4 && expected_data_end_ != 0 && p + 13 == expected_data_end_) return p;
      continue;
    }
    In in(f.data() + p + 9, static_cast<size_t>(len));
    if (op == Op::message_index) {
      // Its size must add up and its channel exist: a chance match of a few bytes will not.
      const uint16_t ch = in.u16();
      const uint32_t n = in.u32();
      if (in.ok && channels_.count(ch) && n % 16 == 0 && 6 + static_cast<uint64_t>(n) == len) return p;
      continue;
    }
    // A chunk counts only if it reads back whole (CRC included); what it holds is kept when the
    // scan gets there.
    McapReader probe;
    probe.schemas_ = schemas_;
    probe.channels_ = channels_;
    if (probe.read_chunk(in, p, 9 + len).empty()) return p;
  }
  return end;
}

void McapReader::count_lost_index(In& in) {
  in.u16();
  const uint32_t n = in.u32();
  if (!in.ok || lost_.empty()) return;
  lost_.back().messages += n / 16;
  lost_.back().messages_known = true;
}

std::string McapReader::read_data(const std::vector<uint8_t>& f, size_t end, bool tolerant, size_t& data_end_at) {
  size_t pos = sizeof kMagic;
  bool first = true;
  data_end_at = 0;
  auto stop = [&](const std::string& why) -> std::string {
    if (!tolerant || first) return why;
    warning_ = why + "; kept everything before offset " + std::to_string(pos);
    return {};
  };
  auto lose = [&](size_t from, size_t length, const std::string& why) {
    lost_.push_back({from, length, 0, false, why});
    last_chunk_lost_ = true;
  };
  while (pos < end) {
    if (end - pos < 9) return stop(at(pos) + "cut short (no room for opcode and length)");
    In h(f.data() + pos, end - pos);
    const uint8_t op = h.u8();
    const uint64_t len = h.u64();
    // A damaged record, in a file read tolerantly: its length may be damaged too, so the scan
    // goes on at the next record found intact after its start. None: the file's end is cut off.
    auto skip = [&](const std::string& why) -> bool {
      const size_t next = find_next_record(f, pos + 1, end);
      if (next == end) return false;
      lose(pos, next - pos, why + "; skipped to the next intact record at offset " + std::to_string(next));
      pos = next;
      return true;
    };
    if (len > end - pos - 9) {
      const std::string why = at(pos) + "length " + std::to_string(len) + " runs past the end of the file";
      if (tolerant && !first && skip(why)) continue;
      return stop(why);
    }
    In in(f.data() + pos + 9, static_cast<size_t>(len));
    const size_t next = pos + 9 + static_cast<size_t>(len);
    if (first && static_cast<Op>(op) != Op::header) return "the first record is not a Header";
    const bool was_first = first;
    first = false;
    const bool after_lost = last_chunk_lost_;
    last_chunk_lost_ = false;
    std::string e;
    switch (static_cast<Op>(op)) {
      case Op::header:
        profile_ = in.str();
        library_ = in.str();
        if (!in.ok) e = "header record is cut short";
        break;
      case Op::schema: e = add_schema(in); break;
      case Op::channel: e = add_channel(in); break;
      case Op::message: e = add_message(in, messages_); break;
      case Op::chunk: e = read_chunk(in, pos, 9 + len); break;
      case Op::message_index:
        // A lost chunk's MessageIndex records say what it held.
        if (after_lost) {
          count_lost_index(in);
          last_chunk_lost_ = true;
        }
        break;
      case Op::metadata: {
        Metadata m;
        m.name = in.str();
        m.values = in.map();
        if (!in.ok) e = "metadata record is cut short";
        else metadata_.push_back(std::move(m));
        break;
      }
      case Op::data_end: {
        const uint32_t crc = in.u32();
        if (!in.ok) e = "data end record is cut short";
        else if (crc != 0 && crc32(f.data(), pos) != crc) e = "data section CRC mismatch";
        // Damage already found and skipped is what the CRC disagrees with; damage outside every
        // chunk (a MessageIndex) is said, and costs nothing. Where the footer puts the data's end
        // tells this record from chance bytes that look like one.
        if (!e.empty() && tolerant && in.ok && next == expected_data_end_) {
          if (lost_.empty()) warning_ = at(pos) + e + ": a damaged byte outside every chunk";
          e.clear();
        }
        if (e.empty()) {
          data_end_at = next;
          return {};
        }
        break;
      }
      case Op::footer: e = "footer inside the data section"; break;
      default: break;  // attachments and the like: not needed to read messages
    }
    if (!e.empty()) {
      if (was_first) return at(pos) + e;
      if (tolerant && skip(at(pos) + e)) continue;
      return stop(at(pos) + e);
    }
    pos = next;
  }
  return tolerant ? stop("no data end record (the file was cut off)") : "no data end record";
}

std::string McapReader::read_summary(const std::vector<uint8_t>& f, uint64_t summary_start, size_t footer_at) {
  size_t pos = static_cast<size_t>(summary_start);
  size_t index_chunks = 0;
  uint64_t stat_messages = UINT64_MAX;
  while (pos < footer_at) {
    if (footer_at - pos < 9) return "summary: " + at(pos) + "cut short";
    In h(f.data() + pos, footer_at - pos);
    const uint8_t op = h.u8();
    const uint64_t len = h.u64();
    if (len > footer_at - pos - 9) return "summary: " + at(pos) + "length runs past the footer";
    In in(f.data() + pos + 9, static_cast<size_t>(len));
    std::string e;
    switch (static_cast<Op>(op)) {
      case Op::schema: e = add_schema(in); break;
      case Op::channel: e = add_channel(in); break;
      case Op::statistics:
        stat_messages = in.u64();
        if (!in.ok) e = "statistics record is cut short";
        break;
      case Op::chunk_index: {
        ChunkInfo ci;
        ci.start = in.u64();
        ci.end = in.u64();
        ci.offset = in.u64();
        ci.length = in.u64();
        if (const uint32_t ml = in.u32(); in.need(ml)) in.pos += ml;  // message index offsets
        in.u64();
        ci.compression = in.str();
        ci.compressed = in.u64();
        ci.uncompressed = in.u64();
        if (!in.ok) {
          e = "chunk index record is cut short";
          break;
        }
        if (index_chunks >= chunks_.size() || chunks_[index_chunks].offset != ci.offset ||
            chunks_[index_chunks].length != ci.length || chunks_[index_chunks].compressed != ci.compressed)
          e = "chunk index entry " + std::to_string(index_chunks) + " does not match the chunk at offset " +
              std::to_string(ci.offset);
        ++index_chunks;
        break;
      }
      default: break;
    }
    if (!e.empty()) return "summary: " + at(pos) + e;
    pos += 9 + static_cast<size_t>(len);
  }
  if (index_chunks != 0 && index_chunks != chunks_.size())
    return "summary indexes " + std::to_string(index_chunks) + " chunks, the file holds " + std::to_string(chunks_.size());
  if (stat_messages != UINT64_MAX && stat_messages != messages_.size())
    return "statistics count " + std::to_string(stat_messages) + " messages, the file holds " + std::to_string(messages_.size());
  return {};
}

size_t McapReader::data_end_by_footer(const std::vector<uint8_t>& f) {
  const size_t footer_at = f.size() - sizeof kMagic - kFooterRecord;
  In ft(f.data() + footer_at, kFooterRecord);
  if (static_cast<Op>(ft.u8()) != Op::footer || ft.u64() != 20) return 0;
  const uint64_t summary_start = ft.u64();
  return summary_start != 0 && summary_start <= footer_at ? static_cast<size_t>(summary_start) : footer_at;
}

std::string McapReader::parse_indexed(const std::vector<uint8_t>& f) {
  const size_t footer_at = f.size() - sizeof kMagic - kFooterRecord;
  In ft(f.data() + footer_at, kFooterRecord);
  const uint8_t op = ft.u8();
  const uint64_t len = ft.u64();
  const uint64_t summary_start = ft.u64();
  const uint64_t summary_offset_start = ft.u64();
  const uint32_t summary_crc = ft.u32();
  if (static_cast<Op>(op) != Op::footer || len != 20) return "bad footer record";
  if (summary_start > footer_at || summary_offset_start > footer_at) return "footer points past itself";
  size_t data_end = 0;
  if (auto e = read_data(f, footer_at, false, data_end); !e.empty()) return e;
  if (summary_start != 0) {
    if (summary_start < data_end) return "summary starts inside the data section";
    if (summary_crc != 0 && crc32(f.data() + summary_start, footer_at + 1 + 8 + 16 - summary_start) != summary_crc)
      return "summary CRC mismatch";
    if (auto e = read_summary(f, summary_start, footer_at); !e.empty()) return e;
    has_summary_ = true;
  }
  return {};
}

std::string McapReader::parse(const std::vector<uint8_t>& f, const ReadOptions& opts) {
  clear();
  if (f.size() < sizeof kMagic || std::memcmp(f.data(), kMagic, sizeof kMagic) != 0) return "not an MCAP file (wrong magic)";
  const bool tail_magic = f.size() >= 2 * sizeof kMagic + kFooterRecord &&
                          std::memcmp(f.data() + f.size() - sizeof kMagic, kMagic, sizeof kMagic) == 0;
  if (!tail_magic) {
    if (!opts.allow_truncated) return "truncated: no footer at the end (cut off by a crash? `flight-recorder recover` repairs it)";
    size_t data_end = 0;
    return read_data(f, f.size(), true, data_end);
  }
  if (auto e = parse_indexed(f); e.empty() || !opts.allow_truncated) return e;
  else {
    // Damaged somewhere: read what can be read, chunk by chunk, as for a file cut off.
    clear();
    expected_data_end_ = data_end_by_footer(f);
    size_t data_end = 0;
    auto te = read_data(f, f.size(), true, data_end);
    if (te.empty() && warning_.empty()) warning_ = e;
    return te;
  }
}

}  // namespace flight::rec
