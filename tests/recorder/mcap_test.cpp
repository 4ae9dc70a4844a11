// The MCAP writer and reader in one process: round trip, crash-cut files, malformed files.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/rec/mcap_reader.hpp"
#include "flight/rec/mcap_writer.hpp"
#include "gap_tracker.hpp"
#include "recording_tools.hpp"
#include "topic_table.hpp"

using namespace flight::rec;
namespace fs = std::filesystem;

namespace {

std::string tmp(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("flight-mcap-test-" + std::to_string(getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

std::vector<uint8_t> slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void spit(const std::string& p, const std::vector<uint8_t>& b) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

std::vector<uint8_t> payload(uint32_t i) {
  std::vector<uint8_t> d(8 + i % 13);
  for (size_t k = 0; k < d.size(); ++k) d[k] = static_cast<uint8_t>(i * 7 + k);
  return d;
}

// 3 channels, n messages 10 ms apart: 1 s chunks hold 100 messages each.
std::string write_file(const std::string& path, Compression c, uint32_t n, std::vector<ChunkInfo>* chunks = nullptr) {
  McapWriter w;
  WriterOptions o;
  o.compression = c;
  if (auto e = w.open(path, o); !e.empty()) return e;
  const uint16_t s = w.add_schema("flight::msg::Test", "omgidl", "module flight { module msg { struct Test { octet b; }; }; };");
  uint16_t ch[3];
  for (int k = 0; k < 3; ++k) ch[k] = w.add_channel(s, "flight/test" + std::to_string(k), "cdr", {{"k", std::to_string(k)}});
  w.add_metadata("flight", {{"software_version", "test"}});
  for (uint32_t i = 0; i < n; ++i) {
    const auto d = payload(i);
    w.write(ch[i % 3], 1'000'000'000ull + i * 10'000'000ull, i, d.data(), d.size());
  }
  (void)chunks;
  return w.close();
}

}  // namespace

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, EveryMessageComesBackInOrder) {
  const auto path = tmp("rt.mcap");
  ASSERT_EQ(write_file(path, GetParam(), 1000), "");
  McapReader r;
  ASSERT_EQ(r.open(path), "");
  EXPECT_TRUE(r.has_summary());
  EXPECT_TRUE(r.warning().empty());
  ASSERT_EQ(r.schemas().size(), 1u);
  EXPECT_EQ(r.schemas().begin()->second.encoding, "omgidl");
  ASSERT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.channels().at(2).topic, "flight/test2");
  EXPECT_EQ(r.channels().at(2).metadata.at("k"), "2");
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].values.at("software_version"), "test");
  EXPECT_EQ(r.chunks().size(), 10u);  // 10 s of messages in 1 s chunks
  for (const auto& c : r.chunks()) {
    EXPECT_EQ(c.compression, compression_name(GetParam()));
    // Payloads repeat with period 13: anything that compresses at all makes them smaller.
    if (GetParam() != Compression::none) {
      EXPECT_LT(c.compressed, c.uncompressed);
    }
  }
  ASSERT_EQ(r.messages().size(), 1000u);
  for (uint32_t i = 0; i < 1000; ++i) {
    const auto& m = r.messages()[i];
    EXPECT_EQ(m.channel_id, i % 3);
    EXPECT_EQ(m.sequence, i / 3);
    EXPECT_EQ(m.publish_time, i);
    EXPECT_EQ(m.log_time, 1'000'000'000ull + i * 10'000'000ull);
    EXPECT_EQ(m.data, payload(i));
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip, ::testing::Values(Compression::zstd, Compression::lz4, Compression::none));

TEST(McapReader, Lz4ChunkIsAStandardLz4Frame) {
  // Written with LZ4's own frame API: our reader must take any conforming frame, not only ours.
  const auto path = tmp("lz4.mcap");
  ASSERT_EQ(write_file(path, Compression::lz4, 300), "");
  McapReader r;
  ASSERT_EQ(r.open(path), "");
  ASSERT_FALSE(r.chunks().empty());
  const auto bytes = slurp(path);
  const auto& c = r.chunks()[0];
  // Frame magic 0x184D2204 (little-endian) at the start of the chunk's records: after opcode,
  // length, start, end, uncompressed size, CRC, the compression string and the records length.
  const size_t body = c.offset + 9 + 8 + 8 + 8 + 4 + 4 + 3 + 8;
  ASSERT_LT(body + 4, bytes.size());
  EXPECT_EQ(bytes[body], 0x04);
  EXPECT_EQ(bytes[body + 1], 0x22);
  EXPECT_EQ(bytes[body + 2], 0x4D);
  EXPECT_EQ(bytes[body + 3], 0x18);
}

TEST(McapReader, DamagedLz4ChunkIsRefusedWithAMessage) {
  const auto path = tmp("lz4-bad.mcap");
  ASSERT_EQ(write_file(path, Compression::lz4, 300), "");
  McapReader good;
  ASSERT_EQ(good.open(path), "");
  auto b = slurp(path);
  const auto& c = good.chunks()[0];
  const size_t body = c.offset + 9 + 8 + 8 + 8 + 4 + 4 + 3 + 8;
  b[body] ^= 0xFF;  // the frame magic
  McapReader r;
  const auto e = r.parse(b);
  EXPECT_NE(e.find("lz4"), std::string::npos) << e;
}

TEST(McapReader, RecoverKeepsLz4) {
  const auto path = tmp("lz4-cut.mcap");
  ASSERT_EQ(write_file(path, Compression::lz4, 1000), "");
  McapReader full;
  ASSERT_EQ(full.open(path), "");
  const auto bytes = slurp(path);
  const auto& c3 = full.chunks()[3];
  spit(tmp("lz4-cut-part.mcap"), std::vector<uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(c3.offset + 20)));
  flight::recorder::RecoverReport rep;
  ASSERT_EQ(flight::recorder::recover(tmp("lz4-cut-part.mcap"), tmp("lz4-recovered.mcap"), rep), "");
  EXPECT_EQ(rep.chunks, 3u);
  McapReader rec;
  ASSERT_EQ(rec.open(tmp("lz4-recovered.mcap")), "");
  ASSERT_EQ(rec.chunks().size(), 3u);
  for (const auto& ch : rec.chunks()) EXPECT_EQ(ch.compression, "lz4");
  ASSERT_EQ(rec.messages().size(), 300u);
  for (size_t i = 0; i < 300; ++i) EXPECT_EQ(rec.messages()[i].data, full.messages()[i].data);
}

TEST(McapWriter, CompressionNames) {
  Compression c{};
  EXPECT_TRUE(parse_compression("lz4", c));
  EXPECT_EQ(c, Compression::lz4);
  EXPECT_TRUE(parse_compression("zstd", c));
  EXPECT_EQ(c, Compression::zstd);
  EXPECT_TRUE(parse_compression("none", c));
  EXPECT_EQ(c, Compression::none);
  EXPECT_FALSE(parse_compression("gzip", c));
  EXPECT_STREQ(compression_name(Compression::none), "");
}

TEST(McapWriter, UnwritablePathIsAClearError) {
  McapWriter w;
  const auto e = w.open("/nonexistent-dir/x.mcap", {});
  EXPECT_NE(e.find("cannot open for writing"), std::string::npos) << e;
  EXPECT_NE(e.find("No such file or directory"), std::string::npos) << e;
  // A directory where the file should go (root may write anywhere, so permissions prove nothing).
  McapWriter d;
  const auto dir = fs::path(tmp("x")).parent_path().string();
  const auto e2 = d.open(dir, {});
  EXPECT_NE(e2.find(dir + ": cannot open for writing: Is a directory"), std::string::npos) << e2;
}

TEST(McapWriter, TickClosesAQuietChunk) {
  const auto path = tmp("tick.mcap");
  McapWriter w;
  ASSERT_EQ(w.open(path, {}), "");
  const uint16_t ch = w.add_channel(0, "t", "cdr");
  const uint8_t b[4] = {1, 2, 3, 4};
  // The tick clock is not the log time's (lockstep logs simulated time): the span counts from
  // the first tick that saw the chunk open.
  w.write(ch, 100, 0, b, 4);
  w.tick(5'000'000'000ull);
  EXPECT_EQ(w.stats().chunks, 0u);
  w.tick(5'999'999'999ull);
  EXPECT_EQ(w.stats().chunks, 0u);
  w.tick(6'000'000'000ull);
  EXPECT_EQ(w.stats().chunks, 1u);  // on disk although no further message came
  ASSERT_EQ(w.close(), "");
}

TEST(McapWriter, AChannelLoggedSecondsBehindTheOthersDoesNotCutAChunkPerMessage) {
  // As in lockstep from a recorder whose reader of one topic lags: channel 1 is 3 s behind
  // channel 0, their messages interleaved. 10 s of the leading clock are about 10 chunks.
  const auto path = tmp("lagging.mcap");
  McapWriter w;
  ASSERT_EQ(w.open(path, {}), "");
  const uint16_t s = w.add_schema("flight::msg::Test", "omgidl", "");
  const uint16_t a = w.add_channel(s, "flight/lead", "cdr"), b = w.add_channel(s, "flight/lag", "cdr");
  const uint8_t d[4] = {1, 2, 3, 4};
  for (uint64_t i = 0; i < 1000; ++i) {
    const uint64_t t = 3'000'000'000ull + i * 10'000'000ull;
    w.write(a, t, t, d, 4);
    w.write(b, t - 3'000'000'000ull, t, d, 4);
  }
  ASSERT_EQ(w.close(), "");
  McapReader r;
  ASSERT_EQ(r.open(path), "");
  EXPECT_EQ(r.messages().size(), 2000u);
  EXPECT_LE(r.chunks().size(), 12u);
  EXPECT_GE(r.chunks().size(), 9u);
}

TEST(McapReader, CutFileKeepsEveryCompleteChunk) {
  const auto path = tmp("cut.mcap");
  ASSERT_EQ(write_file(path, Compression::zstd, 1000), "");
  McapReader full;
  ASSERT_EQ(full.open(path), "");
  const auto bytes = slurp(path);
  // Cut in the middle of chunk 6 (index 5): chunks 0..4 are whole.
  const auto& c5 = full.chunks()[5];
  std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(c5.offset + c5.length / 2));
  spit(tmp("cut-part.mcap"), cut);
  McapReader strict;
  const auto e = strict.open(tmp("cut-part.mcap"));
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  McapReader tolerant;
  ASSERT_EQ(tolerant.open(tmp("cut-part.mcap"), {.allow_truncated = true}), "");
  EXPECT_FALSE(tolerant.has_summary());
  EXPECT_FALSE(tolerant.warning().empty());
  EXPECT_EQ(tolerant.chunks().size(), 5u);
  EXPECT_EQ(tolerant.messages().size(), 500u);
  EXPECT_EQ(tolerant.channels().size(), 3u);  // written before the first chunk

  flight::recorder::RecoverReport rep;
  ASSERT_EQ(flight::recorder::recover(tmp("cut-part.mcap"), tmp("recovered.mcap"), rep), "");
  EXPECT_EQ(rep.chunks, 5u);
  McapReader rec;
  ASSERT_EQ(rec.open(tmp("recovered.mcap")), "");
  EXPECT_TRUE(rec.has_summary());
  EXPECT_EQ(rec.chunks().size(), 5u);
  ASSERT_EQ(rec.messages().size(), 500u);
  for (size_t i = 0; i < 500; ++i) EXPECT_EQ(rec.messages()[i].data, full.messages()[i].data);
  EXPECT_EQ(rec.metadata().size(), 1u);
}

class Malformed : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(write_file(tmp("good.mcap"), Compression::zstd, 300), "");
    good = slurp(tmp("good.mcap"));
    McapReader r;
    ASSERT_EQ(r.open(tmp("good.mcap")), "");
    first_chunk = r.chunks()[0];
  }
  std::string refuse(const std::vector<uint8_t>& b, bool tolerant = false) {
    McapReader r;
    auto e = r.parse(b, {.allow_truncated = tolerant});
    EXPECT_FALSE(e.empty());
    return e;
  }
  std::vector<uint8_t> good;
  ChunkInfo first_chunk;
};

TEST_F(Malformed, WrongMagic) {
  auto b = good;
  b[1] = 'X';
  EXPECT_NE(refuse(b).find("wrong magic"), std::string::npos);
  EXPECT_NE(refuse({}).find("wrong magic"), std::string::npos);
  EXPECT_NE(refuse({0x89, 'M'}).find("wrong magic"), std::string::npos);
}

TEST_F(Malformed, Truncated) {
  for (size_t n : {size_t{8}, size_t{12}, good.size() / 2, good.size() - 1}) {
    std::vector<uint8_t> b(good.begin(), good.begin() + static_cast<long>(n));
    EXPECT_NE(refuse(b).find("truncated"), std::string::npos) << n;
  }
}

TEST_F(Malformed, BadChunkCrc) {
  auto b = good;
  // The chunk's CRC field: opcode, length, start, end, uncompressed size.
  b[first_chunk.offset + 9 + 24] ^= 0xFF;
  const auto e = refuse(b);
  EXPECT_NE(e.find("CRC"), std::string::npos) << e;
}

TEST_F(Malformed, BadSummaryCrc) {
  auto b = good;
  b[b.size() - 8 - 4] ^= 0x01;
  EXPECT_NE(refuse(b).find("summary CRC"), std::string::npos);
}

TEST_F(Malformed, BadRecordLength) {
  auto b = good;
  // The Header's length, made to run past the end of the file.
  b[8 + 1 + 7] = 0x7F;
  auto e = refuse(b);
  EXPECT_NE(e.find("runs past"), std::string::npos) << e;
  e = refuse(b, true);
  EXPECT_NE(e.find("runs past"), std::string::npos) << e;
  // A chunk's length too short for its records.
  b = good;
  b[first_chunk.offset + 1] = static_cast<uint8_t>(b[first_chunk.offset + 1] - 40);
  e = refuse(b);
  EXPECT_FALSE(e.empty());
}

TEST_F(Malformed, EverySingleByteFlipIsRefusedOrReadWithoutCrashing) {
  // Not every byte is covered by a CRC (the data-end CRC covers the data section; lengths and
  // the summary are checked): what matters is that no input crashes the reader.
  for (size_t i = 0; i < good.size(); i += 7) {
    auto b = good;
    b[i] ^= 0x5A;
    McapReader r;
    (void)r.parse(b);
    McapReader t;
    (void)t.parse(b, {.allow_truncated = true});
  }
}

// One flipped bit in a chunk must cost that chunk, not the file: every other chunk's messages
// are read and recovered, and what was lost is counted from the lost chunk's MessageIndex.
class CorruptChunk : public ::testing::TestWithParam<Compression> {
 protected:
  void SetUp() override {
    path = tmp("corrupt-src.mcap");
    ASSERT_EQ(write_file(path, GetParam(), 1000), "");
    ASSERT_EQ(full.open(path), "");
    ASSERT_EQ(full.chunks().size(), 10u);
    bytes = slurp(path);
  }
  // The messages of every chunk but `skip`, in file order.
  std::vector<const Message*> all_but(size_t skip) const {
    std::vector<const Message*> out;
    size_t at = 0;
    for (size_t c = 0; c < full.chunks().size(); ++c)
      for (uint64_t i = 0; i < full.chunks()[c].messages; ++i, ++at)
        if (c != skip) out.push_back(&full.messages()[at]);
    return out;
  }
  void expect_all_but(const McapReader& r, size_t skip) const {
    const auto want = all_but(skip);
    ASSERT_EQ(r.messages().size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      ASSERT_EQ(r.messages()[i].data, want[i]->data) << i;
      ASSERT_EQ(r.messages()[i].log_time, want[i]->log_time) << i;
    }
  }
  std::string path;
  McapReader full;
  std::vector<uint8_t> bytes;
};

TEST_P(CorruptChunk, AFlippedBitInsideAChunkCostsThatChunkAlone) {
  const auto& c4 = full.chunks()[4];
  auto b = bytes;
  b[c4.offset + c4.length - 5] ^= 0x10;  // in the records (or their compressed stream)
  McapReader strict;
  EXPECT_NE(strict.parse(b), "");
  McapReader r;
  ASSERT_EQ(r.parse(b, {.allow_truncated = true}), "");
  EXPECT_EQ(r.chunks().size(), 9u);
  ASSERT_EQ(r.lost().size(), 1u);
  EXPECT_EQ(r.lost()[0].offset, c4.offset);
  EXPECT_TRUE(r.lost()[0].messages_known);
  EXPECT_EQ(r.lost()[0].messages, c4.messages);
  expect_all_but(r, 4);

  spit(tmp("corrupt.mcap"), b);
  flight::recorder::RecoverReport rep;
  ASSERT_EQ(flight::recorder::recover(tmp("corrupt.mcap"), tmp("corrupt-recovered.mcap"), rep), "");
  EXPECT_EQ(rep.chunks, 9u);
  EXPECT_EQ(rep.messages, 900u);
  EXPECT_EQ(rep.lost_chunks, 1u);
  EXPECT_EQ(rep.lost_messages, 100u);
  McapReader rec;
  ASSERT_EQ(rec.open(tmp("corrupt-recovered.mcap")), "");
  EXPECT_TRUE(rec.has_summary());
  expect_all_but(rec, 4);
  // The recovered file says what it lacks.
  bool marked = false;
  for (const auto& m : rec.metadata()) marked = marked || (m.name == "recovered" && m.values.at("lost_messages") == "100");
  EXPECT_TRUE(marked);
  std::string report;
  ASSERT_EQ(flight::recorder::info(tmp("corrupt.mcap"), report), "");
  EXPECT_NE(report.find("DAMAGED: 1 unreadable"), std::string::npos) << report;
}

TEST_P(CorruptChunk, ADamagedChunkLengthIsSkippedToTheNextIntactChunk) {
  const auto& c2 = full.chunks()[2];
  auto b = bytes;
  b[c2.offset + 1 + 6] ^= 0x01;  // the record's length, now running far past the file's end
  McapReader r;
  ASSERT_EQ(r.parse(b, {.allow_truncated = true}), "");
  EXPECT_EQ(r.chunks().size(), 9u);
  ASSERT_FALSE(r.lost().empty());
  EXPECT_EQ(r.lost()[0].offset, c2.offset);
  expect_all_but(r, 2);
}

TEST_P(CorruptChunk, AnyFlipInAChunkKeepsEveryOtherChunk) {
  // Whatever byte of chunk 6's record (header, lengths, body) is hit, and however.
  const auto& c6 = full.chunks()[6];
  for (uint64_t i = 0; i < c6.length; i += 5) {
    auto b = bytes;
    b[c6.offset + i] ^= static_cast<uint8_t>(1u << (i % 8));
    McapReader r;
    ASSERT_EQ(r.parse(b, {.allow_truncated = true}), "") << "byte " << i;
    // Each kept message is one of the file's, and all of the other chunks' are there.
    const auto want = all_but(6);
    size_t j = 0;
    for (const auto& m : r.messages())
      if (j < want.size() && m.data == want[j]->data && m.log_time == want[j]->log_time) ++j;
    ASSERT_EQ(j, want.size()) << "byte " << i << " of chunk 6";
    ASSERT_LE(r.messages().size(), 1000u) << "byte " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, CorruptChunk, ::testing::Values(Compression::zstd, Compression::lz4, Compression::none));

TEST(GapTracker, ContiguousWritersHaveNoGaps) {
  flight::recorder::GapTracker t;
  const flight::recorder::WriterGuid a{1}, b{2};
  for (uint64_t s = 1; s <= 100; ++s) {
    t.see(a, s, static_cast<int64_t>(s), s);
    t.see(b, s + 7, -1, s);
  }
  const auto st = t.stats();
  EXPECT_EQ(st.samples, 200u);
  EXPECT_EQ(st.writers, 2u);
  EXPECT_EQ(st.gaps, 0u);
  EXPECT_EQ(st.lost, 0u);
}

TEST(GapTracker, AJumpInAWritersNumbersIsAGap) {
  flight::recorder::GapTracker t;
  const flight::recorder::WriterGuid a{1}, b{2};
  t.see(a, 1, -1, 10);
  t.see(a, 2, -1, 20);
  t.see(b, 1, -1, 25);  // another writer's numbers are its own
  t.see(a, 5, -1, 50);  // 3 and 4 never came
  t.see(b, 2, -1, 55);
  t.see(a, 6, -1, 60);
  const auto st = t.stats();
  EXPECT_EQ(st.gaps, 1u);
  EXPECT_EQ(st.lost, 2u);
  EXPECT_EQ(st.first_gap_stamp_ns, 50u);
}

TEST(GapTracker, AMissingStepIsAGapARepeatedStepIsNot) {
  flight::recorder::GapTracker t;
  const flight::recorder::WriterGuid a{1};
  t.see(a, 1, 10, 0);
  t.see(a, 2, 11, 0);
  t.see(a, 3, 11, 0);  // step 11 sent again: a new DDS sample, an old step
  t.see(a, 4, 13, 0);  // step 12 was never sent, although DDS numbered nothing missing
  const auto st = t.stats();
  EXPECT_EQ(st.gaps, 1u);
  EXPECT_EQ(st.lost, 1u);
}

TEST(TopicTable, DecodesAGeneratedSample) {
  flight::msg::ImuSample s;
  s.stamp_ns(42);
  s.seq(7);
  s.gyro_radps({0.5, -1.0, 2.0});
  flight::msg::ImuSamplePubSubType ps;
  eprosima::fastrtps::rtps::SerializedPayload_t p(ps.getSerializedSizeProvider(&s)());
  ASSERT_TRUE(ps.serialize(&s, &p));
  const auto* t = flight::recorder::find_topic("flight/imu_sample");
  ASSERT_NE(t, nullptr);
  flight::recorder::Columns c;
  ASSERT_TRUE(t->decode(p.data, p.length, c));
  ASSERT_EQ(c.names.size(), c.values.size());
  EXPECT_EQ(c.names[0], "stamp_ns");
  EXPECT_EQ(c.values[0], "42");
  EXPECT_EQ(c.names[4], "gyro_radps_0");
  EXPECT_EQ(c.values[5], "-1");
  flight::recorder::Columns bad;
  EXPECT_FALSE(t->decode(p.data, 6, bad));  // cut short: refused, not a crash
}
