#pragma once
// What flight-sitl reports about a formation: how close the vehicles came to each other, from the
// simulator's truth (PlantTruth), and when. Plain data in, plain data out, so that tests can
// check it without flying.
#include <cstdint>
#include <string>
#include <vector>

#include "follow_report.hpp"

namespace flight::sitl {

struct Separation {
  double min_m = 0.0;     // smallest distance between any two vehicles' centres
  int64_t stamp_ns = 0;   // when (the truth stamp)
  int a = -1, b = -1;     // which two (indices into the tracks)
  double below_s = 0.0;   // how long some pair was closer than the safety distance
  // The smallest pairwise distance at each instant of track 0 (for the plot), thinned to ~10 Hz.
  std::vector<std::pair<int64_t, double>> series;
};

// Pairwise distances over the instants of tracks[0]; each other track is taken at its newest
// sample not after that instant (in lockstep all share the stamps). Fewer than two tracks, or no
// common time: min_m stays 0 and a == -1.
Separation min_separation(const std::vector<const std::vector<TruthPoint>*>& tracks, double safety_m);

}  // namespace flight::sitl
