#include "flight/rec/mcap_writer.hpp"

#include <cerrno>
#include <cstring>

#include <lz4frame.h>
#include <zstd.h>

namespace flight::rec {

const char* compression_name(Compression c) {
  switch (c) {
    case Compression::zstd: return "zstd";
    case Compression::lz4: return "lz4";
    case Compression::none: break;
  }
  return "";
}

bool parse_compression(const std::string& name, Compression& out) {
  if (name == "zstd") out = Compression::zstd;
  else if (name == "lz4") out = Compression::lz4;
  else if (name == "none" || name.empty()) out = Compression::none;
  else return false;
  return true;
}

McapWriter::~McapWriter() {
  if (f_) close();
}

std::string McapWriter::fail(const std::string& what) {
  if (error_.empty()) error_ = path_ + ": " + what;
  return error_;
}

std::string McapWriter::emit(const Out& o) {
  if (!error_.empty()) return error_;
  if (o.b.empty()) return {};
  if (std::fwrite(o.b.data(), 1, o.b.size(), f_) != o.b.size()) return fail(std::string("write failed: ") + std::strerror(errno));
  data_crc_ = crc32(o.b.data(), o.b.size(), data_crc_);
  offset_ += o.b.size();
  stats_.bytes = offset_;
  return {};
}

std::string McapWriter::open(const std::string& path, const WriterOptions& opts) {
  path_ = path;
  opts_ = opts;
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) return fail(std::string("cannot open for writing: ") + std::strerror(errno));
  Out o;
  o.b.reserve(64);
  for (uint8_t c : kMagic) o.u8(c);
  const size_t at = o.begin_record(Op::header);
  o.str(opts.profile);
  o.str(opts.library);
  o.end_record(at);
  return emit(o);
}

uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  // Schema id 0 means "no schema" in MCAP.
  const auto id = static_cast<uint16_t>(schemas_.size() + 1);
  Out o;
  const size_t at = o.begin_record(Op::schema);
  o.u16(id);
  o.str(name);
  o.str(encoding);
  o.str(data);
  o.end_record(at);
  emit(o);
  schemas_.push_back(std::move(o));
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const StringMap& metadata) {
  const uint16_t id = next_channel_++;
  Out o;
  const size_t at = o.begin_record(Op::channel);
  o.u16(id);
  o.u16(schema_id);
  o.str(topic);
  o.str(message_encoding);
  o.map(metadata);
  o.end_record(at);
  emit(o);
  channels_.push_back(std::move(o));
  channel_counts_[id] = 0;
  return id;
}

std::string McapWriter::add_metadata(const std::string& name, const StringMap& values) {
  Out o;
  const size_t at = o.begin_record(Op::metadata);
  o.str(name);
  o.map(values);
  o.end_record(at);
  meta_indexes_.push_back({offset_, o.b.size(), name});
  return emit(o);
}

std::string McapWriter::write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns, const uint8_t* data,
                              size_t size) {
  if (!error_.empty()) return error_;
  // The span is counted from the chunk's first message, not its earliest: in lockstep a channel
  // whose reader lags logs seconds behind the others, and every message of it would otherwise
  // close a chunk (hundreds of tiny chunks a second from a recorder that is already behind).
  if (chunk_open_ && (log_time_ns >= chunk_first_ + opts_.chunk_duration_ns || chunk_.b.size() + size + 31 > opts_.chunk_size)) {
    if (auto e = flush_chunk(); !e.empty()) return e;
  }
  if (!chunk_open_) {
    chunk_open_ = true;
    chunk_start_ = log_time_ns;
    chunk_first_ = log_time_ns;
    chunk_end_ = log_time_ns;
    chunk_ticked_at_ = UINT64_MAX;
  }
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.b.size());
  const size_t at = chunk_.begin_record(Op::message);
  chunk_.u16(channel_id);
  chunk_.u32(channel_seq_[channel_id]++);
  chunk_.u64(log_time_ns);
  chunk_.u64(publish_time_ns);
  chunk_.bytes(data, size);
  chunk_.end_record(at);
  if (log_time_ns < chunk_start_) chunk_start_ = log_time_ns;
  if (log_time_ns > chunk_end_) chunk_end_ = log_time_ns;
  if (log_time_ns < msg_start_) msg_start_ = log_time_ns;
  if (log_time_ns > msg_end_) msg_end_ = log_time_ns;
  ++channel_counts_[channel_id];
  ++stats_.messages;
  return {};
}

std::string McapWriter::tick(uint64_t now_ns) {
  if (!error_.empty()) return error_;
  if (!chunk_open_) return {};
  if (chunk_ticked_at_ == UINT64_MAX) chunk_ticked_at_ = now_ns;
  if (now_ns >= chunk_ticked_at_ && now_ns - chunk_ticked_at_ >= opts_.chunk_duration_ns) return flush_chunk();
  return {};
}

std::string McapWriter::compress(const std::vector<uint8_t>& raw) {
  if (opts_.compression == Compression::zstd) {
    packed_.resize(ZSTD_compressBound(raw.size()));
    const size_t n = ZSTD_compress(packed_.data(), packed_.size(), raw.data(), raw.size(), opts_.zstd_level);
    if (ZSTD_isError(n)) return fail(std::string("zstd: ") + ZSTD_getErrorName(n));
    packed_.resize(n);
  } else if (opts_.compression == Compression::lz4) {
    // One frame per chunk, with its content size: what MCAP readers expect for "lz4".
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentSize = raw.size();
    prefs.frameInfo.blockSizeID = LZ4F_max4MB;
    prefs.compressionLevel = opts_.lz4_level;
    packed_.resize(LZ4F_compressFrameBound(raw.size(), &prefs));
    const size_t n = LZ4F_compressFrame(packed_.data(), packed_.size(), raw.data(), raw.size(), &prefs);
    if (LZ4F_isError(n)) return fail(std::string("lz4: ") + LZ4F_getErrorName(n));
    packed_.resize(n);
  }
  return {};
}

std::string McapWriter::flush_chunk() {
  if (!chunk_open_) return {};
  chunk_open_ = false;
  const auto& raw = chunk_.b;
  if (auto e = compress(raw); !e.empty()) return e;
  const bool packed = opts_.compression != Compression::none;
  const uint8_t* body = packed ? packed_.data() : raw.data();
  const size_t body_size = packed ? packed_.size() : raw.size();
  const std::string compression = compression_name(opts_.compression);
  ChunkIndexEntry ci{};
  ci.start = chunk_start_;
  ci.end = chunk_end_;
  ci.offset = offset_;
  ci.compressed = body_size;
  ci.uncompressed = raw.size();
  Out o;
  size_t at = o.begin_record(Op::chunk);
  o.u64(chunk_start_);
  o.u64(chunk_end_);
  o.u64(raw.size());
  o.u32(crc32(raw.data(), raw.size()));
  o.str(compression);
  o.u64(body_size);
  o.bytes(body, body_size);
  o.end_record(at);
  ci.length = o.b.size();
  for (const auto& [ch, entries] : chunk_index_) {
    if (entries.empty()) continue;
    ci.index_offsets[ch] = offset_ + o.b.size();
    at = o.begin_record(Op::message_index);
    o.u16(ch);
    o.u32(static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      o.u64(t);
      o.u64(off);
    }
    o.end_record(at);
  }
  ci.index_length = o.b.size() - ci.length;
  chunk_.b.clear();
  chunk_index_.clear();
  if (auto e = emit(o); !e.empty()) return e;
  if (std::fflush(f_) != 0) return fail(std::string("write failed: ") + std::strerror(errno));
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunks;
  return {};
}

std::string McapWriter::close() {
  if (!f_) return error_;
  flush_chunk();
  Out de;
  size_t at = de.begin_record(Op::data_end);
  de.u32(data_crc_);
  de.end_record(at);
  emit(de);

  // Summary: one group per record kind, so that SummaryOffsets can point at each.
  const uint64_t summary_start = offset_;
  Out s;
  struct Group {
    Op op;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Op op, auto&& body) {
    const uint64_t g0 = summary_start + s.b.size();
    body();
    const uint64_t len = summary_start + s.b.size() - g0;
    if (len) groups.push_back({op, g0, len});
  };
  group(Op::schema, [&] {
    for (const auto& r : schemas_) s.bytes(r.b.data(), r.b.size());
  });
  group(Op::channel, [&] {
    for (const auto& r : channels_) s.bytes(r.b.data(), r.b.size());
  });
  group(Op::statistics, [&] {
    at = s.begin_record(Op::statistics);
    s.u64(stats_.messages);
    s.u16(static_cast<uint16_t>(schemas_.size()));
    s.u32(static_cast<uint32_t>(channels_.size()));
    s.u32(0);  // attachments
    s.u32(static_cast<uint32_t>(meta_indexes_.size()));
    s.u32(static_cast<uint32_t>(chunk_indexes_.size()));
    s.u64(stats_.messages ? msg_start_ : 0);
    s.u64(stats_.messages ? msg_end_ : 0);
    Out m;
    for (const auto& [ch, n] : channel_counts_) {
      m.u16(ch);
      m.u64(n);
    }
    s.u32(static_cast<uint32_t>(m.b.size()));
    s.bytes(m.b.data(), m.b.size());
    s.end_record(at);
  });
  group(Op::metadata_index, [&] {
    for (const auto& mi : meta_indexes_) {
      at = s.begin_record(Op::metadata_index);
      s.u64(mi.offset);
      s.u64(mi.length);
      s.str(mi.name);
      s.end_record(at);
    }
  });
  group(Op::chunk_index, [&] {
    const std::string compression = compression_name(opts_.compression);
    for (const auto& ci : chunk_indexes_) {
      at = s.begin_record(Op::chunk_index);
      s.u64(ci.start);
      s.u64(ci.end);
      s.u64(ci.offset);
      s.u64(ci.length);
      Out m;
      for (const auto& [ch, off] : ci.index_offsets) {
        m.u16(ch);
        m.u64(off);
      }
      s.u32(static_cast<uint32_t>(m.b.size()));
      s.bytes(m.b.data(), m.b.size());
      s.u64(ci.index_length);
      s.str(compression);
      s.u64(ci.compressed);
      s.u64(ci.uncompressed);
      s.end_record(at);
    }
  });
  const uint64_t summary_offset_start = summary_start + s.b.size();
  for (const auto& g : groups) {
    at = s.begin_record(Op::summary_offset);
    s.u8(static_cast<uint8_t>(g.op));
    s.u64(g.start);
    s.u64(g.length);
    s.end_record(at);
  }
  // The summary CRC covers the summary and the footer up to the CRC field itself.
  at = s.begin_record(Op::footer);
  s.u64(summary_start);
  s.u64(summary_offset_start);
  s.end_record(at);
  s.put64(at, 8 + 8 + 4);
  s.u32(crc32(s.b.data(), s.b.size()));
  s.bytes(kMagic, sizeof kMagic);
  emit(s);
  if (std::fclose(f_) != 0) fail(std::string("close failed: ") + std::strerror(errno));
  f_ = nullptr;
  return error_;
}

}  // namespace flight::rec
