// flight-sitl's check of its recording, on files made here: what makes a recording incomplete.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "flight/rec/mcap_writer.hpp"
#include "recording_check.hpp"

namespace fs = std::filesystem;
using flight::sitl::RecordingExpectation;

namespace {

constexpr uint64_t kMs = 1'000'000;

std::string tmp(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("flight-recording-check-" + std::to_string(getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

struct Shape {
  uint64_t truth_end_ms = 10'000;  // plant_truth stamps 0, 2, 4 ... ms up to this
  uint64_t status_end_ms = 10'000;  // controller_status every 100 ms up to this
  bool stats = true;                // the recorder finished (recorder_stats written)
  std::string gaps = "0", lost = "0";
};

// A recording as flight-recorder writes one: truth at 500 Hz, status at 10 Hz, stamps as publish time.
std::string write(const std::string& name, const Shape& s) {
  const auto path = tmp(name);
  flight::rec::McapWriter w;
  EXPECT_EQ(w.open(path, {}), "");
  const uint16_t sc = w.add_schema("flight::msg::T", "omgidl", "");
  const uint16_t truth = w.add_channel(sc, "flight/plant_truth", "cdr"), status = w.add_channel(sc, "flight/controller_status", "cdr");
  w.add_channel(sc, "flight/control_request", "cdr");  // never sent: no span to cover
  w.add_metadata("flight", {{"recorder", "flight-recorder"}});
  const uint8_t d[4] = {0, 1, 0, 0};
  for (uint64_t t = 0; t <= 10'000; t += 2) {
    if (t <= s.truth_end_ms) w.write(truth, t * kMs, t * kMs, d, 4);
    if (t % 100 == 0 && t <= s.status_end_ms) w.write(status, t * kMs, t * kMs, d, 4);
  }
  if (s.stats) {
    w.close_chunk();
    w.add_metadata("recorder_stats", {{"gaps", s.gaps}, {"lost", s.lost}, {"queue_dropped", "0"}});
    w.add_metadata("recorder_gaps", {{"flight/plant_truth", "samples=1 writers=1 gaps=" + s.gaps + " lost=" + s.lost}});
  }
  EXPECT_EQ(w.close(), "");
  return path;
}

RecordingExpectation flight_of(const std::string& path) {
  RecordingExpectation e;
  e.path = path;
  e.start_ns = 0;
  e.end_ns = 10'000 * kMs;
  e.counts["flight/plant_truth"] = 5001;
  return e;
}

}  // namespace

TEST(RecordingCheck, AWholeRecordingIsComplete) {
  const auto c = flight::sitl::check_recording(flight_of(write("whole.mcap", {})));
  EXPECT_TRUE(c.complete) << c.why;
  EXPECT_EQ(c.json["topics"]["flight/plant_truth"]["messages"], 5001);
  EXPECT_NEAR(c.json["topics"]["flight/plant_truth"]["last_s"].get<double>(), 10.0, 1e-9);
}

TEST(RecordingCheck, ATopicThatEndsEarlyIsIncomplete) {
  Shape s;
  s.truth_end_ms = 9'000;
  const auto c = flight::sitl::check_recording(flight_of(write("tail.mcap", s)));
  EXPECT_FALSE(c.complete);
  EXPECT_NE(c.why.find("flight/plant_truth ends 1.00 s before the flight"), std::string::npos) << c.why;
  EXPECT_NE(c.why.find("flight/plant_truth has 4501 of the 5001 samples flight-sitl received"), std::string::npos) << c.why;
}

TEST(RecordingCheck, ASparseTopicIsAllowedAFewOfItsIntervals) {
  // Status every 100 ms ending 0.3 s early is within the tolerance (0.5 s, or three intervals); 0.6 s
  // early is not.
  Shape s;
  s.status_end_ms = 9'700;
  EXPECT_TRUE(flight::sitl::check_recording(flight_of(write("sparse-ok.mcap", s))).complete);
  s.status_end_ms = 9'400;
  const auto c = flight::sitl::check_recording(flight_of(write("sparse-short.mcap", s)));
  EXPECT_FALSE(c.complete);
  EXPECT_NE(c.why.find("flight/controller_status ends 0.60 s before the flight"), std::string::npos) << c.why;
}

TEST(RecordingCheck, AGapTheRecorderFoundIsIncomplete) {
  Shape s;
  s.gaps = "2";
  s.lost = "7";
  const auto c = flight::sitl::check_recording(flight_of(write("gaps.mcap", s)));
  EXPECT_FALSE(c.complete);
  EXPECT_NE(c.why.find("7 samples lost in 2 gaps (flight/plant_truth 7)"), std::string::npos) << c.why;
  EXPECT_EQ(c.json["topics"]["flight/plant_truth"]["lost"], 7);
}

TEST(RecordingCheck, ARecordingTheRecorderNeverFinishedIsIncomplete) {
  Shape s;
  s.stats = false;
  auto e = flight_of(write("unfinished.mcap", s));
  e.recorder_failure = "flight-recorder exited with code 5 during the flight";
  const auto c = flight::sitl::check_recording(e);
  EXPECT_FALSE(c.complete);
  EXPECT_EQ(c.why.rfind("flight-recorder exited with code 5 during the flight; ", 0), 0u) << c.why;
  EXPECT_NE(c.why.find("the recorder did not finish (no recorder_stats)"), std::string::npos) << c.why;
}

TEST(RecordingCheck, AMissingFileIsIncomplete) {
  auto e = flight_of(tmp("none.mcap"));
  const auto c = flight::sitl::check_recording(e);
  EXPECT_FALSE(c.complete);
  EXPECT_NE(c.why.find("cannot read"), std::string::npos) << c.why;
}
