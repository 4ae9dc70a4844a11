#pragma once
// Writes an MCAP file (https://mcap.dev/spec): Header; Schema, Channel and Metadata records at the
// start of the data section (so that a file cut off by a crash still names its channels); Messages
// in Chunks bounded in time and size, each followed by its MessageIndex records; then DataEnd, a
// summary (Schemas, Channels, Statistics, MetadataIndex, ChunkIndex), SummaryOffsets and Footer.
//
// Crash safety: each chunk is handed to the kernel (fflush) as soon as it is closed, so a process
// killed with SIGKILL loses at most the open chunk. Not thread-safe: one writer thread owns it.
// Errors (disk full, unwritable path) come back as text; after one, every call fails the same way.
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "flight/rec/mcap_format.hpp"

namespace flight::rec {

// lz4 is the LZ4 frame format (MCAP's "lz4"): a few times cheaper to compress than zstd at a
// larger file, for a recorder that must stay out of the flight's way on a small computer.
enum class Compression { none, zstd, lz4 };

// The chunk compression string MCAP writes for c: "", "zstd" or "lz4".
const char* compression_name(Compression c);
// Parses "none", "" , "zstd" or "lz4"; false for anything else.
bool parse_compression(const std::string& name, Compression& out);

struct WriterOptions {
  Compression compression = Compression::zstd;
  int zstd_level = 3;
  int lz4_level = 0;  // 0: LZ4's fast mode; 3 and up: LZ4 HC, slower
  uint64_t chunk_duration_ns = 1'000'000'000;  // by log time, and by tick() when no message comes
  size_t chunk_size = 4u << 20;                 // uncompressed bytes
  std::string profile;                          // "" : no well-known profile (ours is plain CDR)
  std::string library = "flight-rec";
};

struct WriterStats {
  uint64_t messages = 0;
  uint64_t chunks = 0;
  uint64_t bytes = 0;  // written to the file so far
};

class McapWriter {
 public:
  McapWriter() = default;
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Returns an empty string on success.
  std::string open(const std::string& path, const WriterOptions& opts);
  // Schemas, channels and metadata go before the first message.
  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const StringMap& metadata = {});
  std::string add_metadata(const std::string& name, const StringMap& values);
  std::string write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns, const uint8_t* data,
                    size_t size);
  // Closes the open chunk once chunk_duration_ns have passed on now_ns's clock since the first
  // tick that saw it open (a quiet topic set must not keep the last second unwritten). That clock
  // need not be the log time's: in lockstep the log time is simulated time, which stands still
  // while the flight waits, and the ticks come from CLOCK_MONOTONIC.
  std::string tick(uint64_t now_ns);
  // Closes the open chunk now (recover uses it to keep the original chunk boundaries).
  std::string close_chunk() { return error_.empty() ? flush_chunk() : error_; }
  // Closes the last chunk, writes the summary and the footer, closes the file.
  std::string close();
  [[nodiscard]] const WriterStats& stats() const { return stats_; }
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  struct ChunkIndexEntry {
    uint64_t start, end, offset, length, index_length, compressed, uncompressed;
    std::map<uint16_t, uint64_t> index_offsets;
  };
  struct MetaIndexEntry {
    uint64_t offset, length;
    std::string name;
  };
  std::string flush_chunk();
  std::string compress(const std::vector<uint8_t>& raw);
  std::string emit(const Out& o);
  std::string fail(const std::string& what);

  std::FILE* f_ = nullptr;
  std::string path_, error_;
  WriterOptions opts_;
  uint32_t data_crc_ = 0;
  uint64_t offset_ = 0;
  std::vector<Out> schemas_, channels_;  // their records, repeated in the summary
  uint16_t next_channel_ = 0;
  std::map<uint16_t, uint64_t> channel_counts_;
  std::map<uint16_t, uint32_t> channel_seq_;
  Out chunk_;  // uncompressed records of the open chunk
  std::vector<uint8_t> packed_;  // kept between chunks: no allocation per chunk
  uint64_t chunk_start_ = 0, chunk_end_ = 0, chunk_first_ = 0, chunk_ticked_at_ = UINT64_MAX;
  bool chunk_open_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel -> (log time, offset)
  std::vector<ChunkIndexEntry> chunk_indexes_;
  std::vector<MetaIndexEntry> meta_indexes_;
  uint64_t msg_start_ = UINT64_MAX, msg_end_ = 0;
  WriterStats stats_;
};

}  // namespace flight::rec
