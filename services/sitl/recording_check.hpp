#pragma once
// Whether flight-sitl --record's file holds the whole flight. The recorder can see a gap in a
// writer's numbers, but not a tail its writers never delivered (a publisher killed on shutdown
// took its unacknowledged samples with it), nor a recording it never finished; flight-sitl knows
// the flight's span and what it received itself, and compares.
#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace flight::sitl {

struct RecordingExpectation {
  std::string path;
  // The flight's span on its messages' stamps (simulated time in lockstep, else
  // CLOCK_MONOTONIC): every topic recorded must reach both ends, within tolerance_s or a few
  // of its own intervals if those are longer.
  int64_t start_ns = 0, end_ns = 0;
  double tolerance_s = 0.5;
  // Channel topic -> messages flight-sitl received of it; the file must hold exactly as many
  // (lockstep only: in real time the two best-effort readers each lose their own samples).
  std::map<std::string, uint64_t> counts;
  // Set when the recorder stopped before the flight did, or ended badly: why.
  std::string recorder_failure;
};

struct RecordingCheck {
  bool complete = false;
  std::string why;  // "" when complete; else every shortfall found, "; "-separated
  nlohmann::json json;
};

RecordingCheck check_recording(const RecordingExpectation& e);

}  // namespace flight::sitl
