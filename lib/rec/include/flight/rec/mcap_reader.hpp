#pragma once
// Reads an MCAP file written by McapWriter or any other conforming writer: checks the magic, every
// record length, the chunk CRCs, the data-section CRC and the summary CRC, decompresses chunks
// (zstd, lz4 frames, or none), and cross-checks the summary (chunk index, statistics) against the chunks found.
//
// A file without its footer (a recorder killed mid-flight), or with a damaged record, is refused
// unless allow_truncated is set; then the data section is scanned chunk by chunk, and everything
// up to an incomplete end is kept, with a warning saying where it stopped. A chunk that does not
// read back (a flipped bit: its CRC, its compressed stream) is skipped and listed in lost(), with
// the count of messages its MessageIndex records say it held; where a record's length itself is
// damaged the scan looks for the next intact chunk. No malformed input crashes or throws: open()
// returns the reason as text.
//
// The whole file is held in memory: recordings here are tens of MB.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "flight/rec/mcap_format.hpp"

namespace flight::rec {

struct Schema {
  uint16_t id = 0;
  std::string name, encoding, data;
};
struct Channel {
  uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  StringMap metadata;
};
struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0, publish_time = 0;
  std::vector<uint8_t> data;
};
struct ChunkInfo {
  uint64_t offset = 0, length = 0, start = 0, end = 0, compressed = 0, uncompressed = 0, messages = 0;
  std::string compression;
};
struct Metadata {
  std::string name;
  StringMap values;
};

// A stretch of a damaged file that was skipped: a chunk that does not read back, or bytes
// between the last intact record and the next one found.
struct LostRange {
  uint64_t offset = 0, length = 0;
  uint64_t messages = 0;        // what its MessageIndex records count (0 when they are lost too)
  bool messages_known = false;  // some MessageIndex record of it survived
  std::string why;
};

struct ReadOptions {
  bool allow_truncated = false;
};

class McapReader {
 public:
  // Returns an empty string on success, else why the file was refused.
  std::string open(const std::string& path, const ReadOptions& opts = {});
  std::string parse(const std::vector<uint8_t>& file, const ReadOptions& opts = {});

  [[nodiscard]] const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  [[nodiscard]] const std::map<uint16_t, Channel>& channels() const { return channels_; }
  [[nodiscard]] const std::vector<Message>& messages() const { return messages_; }  // in file order
  [[nodiscard]] const std::vector<ChunkInfo>& chunks() const { return chunks_; }
  [[nodiscard]] const std::vector<Metadata>& metadata() const { return metadata_; }
  [[nodiscard]] const std::string& profile() const { return profile_; }
  [[nodiscard]] const std::string& library() const { return library_; }
  // True when the footer and summary were present and checked.
  [[nodiscard]] bool has_summary() const { return has_summary_; }
  // Set when allow_truncated let a damaged or cut-off file through.
  [[nodiscard]] const std::string& warning() const { return warning_; }
  // What allow_truncated skipped in the middle of the file, in file order.
  [[nodiscard]] const std::vector<LostRange>& lost() const { return lost_; }

 private:
  std::string parse_indexed(const std::vector<uint8_t>& f);
  static size_t data_end_by_footer(const std::vector<uint8_t>& f);
  std::string read_data(const std::vector<uint8_t>& f, size_t end, bool tolerant, size_t& data_end_at);
  std::string read_chunk(In& in, uint64_t offset, uint64_t length);
  size_t find_next_record(const std::vector<uint8_t>& f, size_t from, size_t end);
  void count_lost_index(In& in);
  std::string read_summary(const std::vector<uint8_t>& f, uint64_t summary_start, size_t footer_at);
  std::string add_schema(In& in);
  std::string add_channel(In& in);
  std::string add_message(In& in, std::vector<Message>& out);
  void clear();

  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<Message> messages_;
  std::vector<ChunkInfo> chunks_;
  std::vector<Metadata> metadata_;
  std::vector<LostRange> lost_;
  bool last_chunk_lost_ = false;
  size_t expected_data_end_ = 0;  // where the footer says the data section ends (0: no footer)  // the MessageIndex records that follow count lost messages
  std::string profile_, library_, warning_;
  bool has_summary_ = false;
};

}  // namespace flight::rec
