#include "recording_check.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "flight/rec/mcap_reader.hpp"

namespace flight::sitl {

namespace {

const rec::StringMap* metadata(const rec::McapReader& r, const std::string& name) {
  for (const auto& m : r.metadata())
    if (m.name == name) return &m.values;
  return nullptr;
}

uint64_t number(const rec::StringMap* m, const std::string& key) {
  return m && m->count(key) ? std::strtoull(m->at(key).c_str(), nullptr, 10) : 0;
}

// recorder_gaps values: "samples=10 writers=1 gaps=2 lost=5".
uint64_t field_of(const std::string& text, const std::string& key) {
  const auto at = (" " + text).find(" " + key + "=");
  return at == std::string::npos ? 0 : std::strtoull(text.c_str() + at + key.size() + 1, nullptr, 10);
}

bool event_topic(const std::string& topic) {
  // Requests and their replies come when someone asks: no span to cover.
  for (const char* t : {"flight/control_request", "flight/control_reply"})
    if (topic.size() >= std::string(t).size() && topic.compare(topic.size() - std::string(t).size(), std::string::npos, t) == 0)
      return true;
  return false;
}

std::string secs(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f s", s);
  return b;
}

}  // namespace

RecordingCheck check_recording(const RecordingExpectation& e) {
  RecordingCheck out;
  std::vector<std::string> why;
  nlohmann::json topics = nlohmann::json::object();
  if (!e.recorder_failure.empty()) why.push_back(e.recorder_failure);
  rec::McapReader r;
  const std::string err = r.open(e.path, {.allow_truncated = true});
  if (!err.empty()) {
    why.push_back("cannot read " + e.path + ": " + err);
  } else {
    if (!r.has_summary()) why.push_back("the file has no summary (" + (r.warning().empty() ? std::string("not closed") : r.warning()) + ")");
    if (!r.lost().empty()) why.push_back(std::to_string(r.lost().size()) + " damaged chunk(s)");
    const auto* stats = metadata(r, "recorder_stats");
    const auto* gaps = metadata(r, "recorder_gaps");
    if (!stats) why.push_back("the recorder did not finish (no recorder_stats)");
    if (number(stats, "gaps")) {
      std::string where;
      if (gaps)
        for (const auto& [topic, text] : *gaps)
          if (field_of(text, "gaps")) where += (where.empty() ? "" : ", ") + topic + " " + std::to_string(field_of(text, "lost"));
      why.push_back(std::to_string(number(stats, "lost")) + " samples lost in " + std::to_string(number(stats, "gaps")) +
                    " gaps (" + where + ")");
    }
    if (number(stats, "queue_dropped")) why.push_back(std::to_string(number(stats, "queue_dropped")) + " samples dropped from the recorder's queue");
    struct Span {
      uint64_t count = 0;
      int64_t first = 0, last = 0;
    };
    std::map<uint16_t, Span> spans;
    for (const auto& m : r.messages()) {
      Span& s = spans[m.channel_id];
      // Publish time is the message's own stamp, on the flight's clock in both time modes; log
      // time of an unstepped topic in lockstep is the recorder's own (lagging) view of it.
      const auto t = static_cast<int64_t>(m.publish_time);
      if (s.count == 0 || t < s.first) s.first = t;
      if (s.count == 0 || t > s.last) s.last = t;
      ++s.count;
    }
    std::map<std::string, Span> by_topic;
    for (const auto& [id, c] : r.channels()) by_topic[c.topic] = spans.count(id) ? spans.at(id) : Span{};
    for (const auto& [topic, s] : by_topic) {
      nlohmann::json j = {{"messages", s.count}};
      if (gaps && gaps->count(topic)) {
        j["gaps"] = field_of(gaps->at(topic), "gaps");
        j["lost"] = field_of(gaps->at(topic), "lost");
      }
      if (s.count) {
        j["first_s"] = static_cast<double>(s.first - e.start_ns) * 1e-9;
        j["last_s"] = static_cast<double>(s.last - e.start_ns) * 1e-9;
      }
      if (s.count && !event_topic(topic)) {
        // A topic sent now and then (status) is allowed a few of its own intervals.
        const double interval = s.count > 1 ? static_cast<double>(s.last - s.first) * 1e-9 / static_cast<double>(s.count - 1) : 0.0;
        const double tol = std::max(e.tolerance_s, 3.0 * interval);
        const double late = static_cast<double>(s.first - e.start_ns) * 1e-9;
        const double early = static_cast<double>(e.end_ns - s.last) * 1e-9;
        if (late > tol) why.push_back(topic + " starts " + secs(late) + " after the flight");
        if (early > tol) why.push_back(topic + " ends " + secs(early) + " before the flight");
      }
      topics[topic] = j;
    }
    for (const auto& [topic, n] : e.counts) {
      const uint64_t got = by_topic.count(topic) ? by_topic.at(topic).count : 0;
      if (got != n) why.push_back(topic + " has " + std::to_string(got) + " of the " + std::to_string(n) + " samples flight-sitl received");
    }
    out.json["gaps"] = number(stats, "gaps");
    out.json["lost"] = number(stats, "lost");
    out.json["queue_dropped"] = number(stats, "queue_dropped");
    out.json["repeats_dropped"] = number(stats, "repeats_dropped");
    out.json["damaged_chunks"] = r.lost().size();
    out.json["messages"] = r.messages().size();
  }
  for (const auto& w : why) out.why += (out.why.empty() ? "" : "; ") + w;
  out.complete = why.empty();
  out.json["path"] = e.path;
  out.json["complete"] = out.complete;
  out.json["incomplete_because"] = out.why;
  out.json["topics"] = topics;
  return out;
}

}  // namespace flight::sitl
