#include "recording_tools.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include "flight/rec/mcap_reader.hpp"
#include "flight/rec/mcap_writer.hpp"
#include "topic_table.hpp"

namespace flight::recorder {

namespace {
std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

const rec::StringMap* metadata(const rec::McapReader& r, const std::string& name) {
  for (const auto& m : r.metadata())
    if (m.name == name) return &m.values;
  return nullptr;
}

// "samples=10 writers=1 gaps=2 lost=5" (recorder_gaps) -> the value of key, or 0.
uint64_t field_of(const std::string& text, const std::string& key) {
  const auto at = (" " + text).find(" " + key + "=");
  return at == std::string::npos ? 0 : std::strtoull(text.c_str() + at + key.size() + 1, nullptr, 10);
}

std::string csv_quote(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string q = "\"";
  for (char ch : v) {
    if (ch == '"') q += '"';
    q += ch;
  }
  return q + "\"";
}
}  // namespace

std::string info(const std::string& path, std::string& report) {
  rec::McapReader r;
  if (auto e = r.open(path, {.allow_truncated = true}); !e.empty()) return e;
  struct Stat {
    uint64_t count = 0, first = 0, last = 0, max_gap = 0, gap_at = 0;
  };
  std::map<uint16_t, Stat> st;
  uint64_t t0 = UINT64_MAX, t1 = 0;
  for (const auto& m : r.messages()) {
    auto& s = st[m.channel_id];
    if (s.count) {
      const uint64_t gap = m.log_time > s.last ? m.log_time - s.last : 0;
      if (gap > s.max_gap) {
        s.max_gap = gap;
        s.gap_at = m.log_time;
      }
    } else {
      s.first = m.log_time;
    }
    s.last = m.log_time;
    ++s.count;
    t0 = std::min(t0, m.log_time);
    t1 = std::max(t1, m.log_time);
  }
  const double dur = r.messages().empty() ? 0.0 : static_cast<double>(t1 - t0) * 1e-9;
  report = path + ": " + std::to_string(r.messages().size()) + " messages in " + std::to_string(r.chunks().size()) +
           " chunks" + (r.chunks().empty() ? "" : " (" + (r.chunks()[0].compression.empty() ? std::string("uncompressed") : r.chunks()[0].compression) + ")") +
           ", " + fmt("%.3f s", dur) + (r.has_summary() ? ", summary ok" : ", NO SUMMARY") + "\n";
  if (!r.warning().empty()) report += "warning: " + r.warning() + "\n";
  if (!r.lost().empty()) {
    uint64_t n = 0;
    for (const auto& l : r.lost()) n += l.messages;
    report += "DAMAGED: " + std::to_string(r.lost().size()) + " unreadable chunk(s) or stretch(es), " + std::to_string(n) +
              " messages lost in them (`flight-recorder recover` keeps the rest)\n";
  }
  // What the recorder itself found missing; a recording of ours without it did not end cleanly.
  const auto* stats = metadata(r, "recorder_stats");
  const auto* per_channel = metadata(r, "recorder_gaps");
  if (stats && stats->count("gaps") && stats->at("gaps") != "0")
    report += "GAPS: " + stats->at("lost") + " samples never reached the recorder, in " + stats->at("gaps") +
              " gaps (column lost)\n";
  if (stats && stats->count("queue_dropped") && stats->at("queue_dropped") != "0")
    report += "DROPPED: " + stats->at("queue_dropped") + " samples dropped from the recorder's full queue\n";
  const auto* flight = metadata(r, "flight");
  if (!stats && flight && flight->count("recorder"))
    report += "INCOMPLETE: no recorder_stats: the recorder did not finish (killed, or its disk full)\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-30s %-18s %9s %10s %12s %10s %6s\n", "topic", "type", "count", "rate (Hz)",
                "max gap (ms)", "gap at (s)", "lost");
  report += line;
  for (const auto& [id, c] : r.channels()) {
    const auto it = st.find(id);
    const Stat s = it == st.end() ? Stat{} : it->second;
    const auto sc = r.schemas().find(c.schema_id);
    const std::string type = sc == r.schemas().end() ? "?" : sc->second.name.substr(sc->second.name.rfind(':') + 1);
    const double span = static_cast<double>(s.last - s.first) * 1e-9;
    const double rate = s.count > 1 && span > 0 ? static_cast<double>(s.count - 1) / span : 0.0;
    const uint64_t lost = per_channel && per_channel->count(c.topic) ? field_of(per_channel->at(c.topic), "lost") : 0;
    std::snprintf(line, sizeof line, "%-30s %-18s %9llu %10.1f %12.1f %10.3f %6llu\n", c.topic.c_str(), type.c_str(),
                  static_cast<unsigned long long>(s.count), rate, static_cast<double>(s.max_gap) * 1e-6,
                  s.max_gap ? static_cast<double>(s.gap_at - t0) * 1e-9 : 0.0, static_cast<unsigned long long>(lost));
    report += line;
  }
  for (const auto& md : r.metadata()) {
    report += "metadata " + md.name + ":";
    for (const auto& [k, v] : md.values) report += " " + k + (v.size() > 40 || v.find('\n') != std::string::npos ? " (" + std::to_string(v.size()) + " bytes)" : "=" + v);
    report += "\n";
  }
  return {};
}

std::string export_csv(const std::string& path, const std::string& dir, std::string& report) {
  rec::McapReader r;
  if (auto e = r.open(path, {.allow_truncated = true}); !e.empty()) return e;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return dir + ": " + ec.message();
  struct Out {
    std::ofstream f;
    std::string file;
    const TopicType* type = nullptr;
    uint64_t rows = 0;
    size_t columns = 0;
  };
  std::map<uint16_t, Out> outs;
  for (const auto& [id, c] : r.channels()) {
    Out o;
    o.type = find_topic(c.topic);
    if (!o.type) continue;  // a topic this build does not know: no decoder
    std::string name = c.topic;
    std::replace(name.begin(), name.end(), '/', '_');
    o.file = (std::filesystem::path(dir) / (name + ".csv")).string();
    outs.emplace(id, std::move(o));
  }
  for (const auto& m : r.messages()) {
    auto it = outs.find(m.channel_id);
    if (it == outs.end()) continue;
    Out& o = it->second;
    Columns cols;
    if (!o.type->decode(m.data.data(), m.data.size(), cols))
      return path + ": message " + std::to_string(m.sequence) + " on " + o.type->topic + " does not decode as " + o.type->type;
    if (!o.f.is_open()) {
      o.f.open(o.file);
      if (!o.f) return o.file + ": cannot write";
      o.f << "log_time_ns,publish_time_ns";
      for (const auto& n : cols.names) o.f << ',' << n;
      o.f << '\n';
      o.columns = cols.names.size();
    }
    o.f << m.log_time << ',' << m.publish_time;
    for (const auto& v : cols.values) o.f << ',' << csv_quote(v);
    o.f << '\n';
    ++o.rows;
  }
  for (auto& [id, o] : outs) {
    if (!o.f.is_open()) continue;
    o.f.close();
    if (!o.f) return o.file + ": write failed";
    report += o.file + ": " + std::to_string(o.rows) + " rows, " + std::to_string(o.columns + 2) + " columns\n";
  }
  return {};
}

std::string recover(const std::string& in, const std::string& out, RecoverReport& report) {
  rec::McapReader r;
  if (auto e = r.open(in, {.allow_truncated = true}); !e.empty()) return e;
  report.warning = r.warning();
  rec::WriterOptions opts;
  // The original's compression (the reader read it, so it is one we write); zstd when no chunk says.
  if (r.chunks().empty() || !rec::parse_compression(r.chunks()[0].compression, opts.compression))
    opts.compression = rec::Compression::zstd;
  opts.chunk_duration_ns = UINT64_MAX / 2;  // boundaries come from the original chunks
  opts.chunk_size = SIZE_MAX / 2;
  opts.library = r.library().empty() ? "flight-rec" : r.library() + " (recovered)";
  opts.profile = r.profile();
  rec::McapWriter w;
  if (auto e = w.open(out, opts); !e.empty()) return e;
  std::map<uint16_t, uint16_t> schema_ids, channel_ids;
  for (const auto& [id, s] : r.schemas()) schema_ids[id] = w.add_schema(s.name, s.encoding, s.data);
  for (const auto& [id, c] : r.channels()) channel_ids[id] = w.add_channel(schema_ids[c.schema_id], c.topic, c.message_encoding, c.metadata);
  for (const auto& md : r.metadata()) w.add_metadata(md.name, md.values);
  for (const auto& l : r.lost()) {
    ++report.lost_chunks;
    report.lost_messages += l.messages;
    if (!l.messages_known) ++report.lost_unknown;
  }
  // The recovered file says what it lacks, so that it is not taken for a whole recording.
  if (report.lost_chunks)
    w.add_metadata("recovered", {{"from", in},
                                 {"lost_chunks", std::to_string(report.lost_chunks)},
                                 {"lost_messages", std::to_string(report.lost_messages)},
                                 {"lost_uncounted_chunks", std::to_string(report.lost_unknown)},
                                 {"warning", report.warning}});
  size_t next = 0;
  for (const auto& ch : r.chunks()) {
    for (uint64_t i = 0; i < ch.messages && next < r.messages().size(); ++i, ++next) {
      const auto& m = r.messages()[next];
      w.write(channel_ids[m.channel_id], m.log_time, m.publish_time, m.data.data(), m.data.size());
    }
    w.close_chunk();
    ++report.chunks;
  }
  report.messages = next;
  return w.close();
}

}  // namespace flight::recorder
