#pragma once
// Vetting a controller plugin before it may fly: create(), handover() and a few hundred step()
// calls on recent real inputs run in a separate process, flight-plugin-vet, so that a plugin that
// crashes, hangs or allocates without bound is refused without harming flightd.
//
// The child is started with posix_spawn, not fork(): a fork of the multi-threaded daemon would
// copy the DDS threads' locks in whatever state they were, and the child could deadlock on them.
// The child reports its stage on stdout as it goes ("stage create", "stage step 17", ...), so a
// crash is told by where it happened. [non-rt]
#include <cstdint>
#include <string>
#include <vector>

#include "flight/plugin_api.h"

namespace flight::daemon {

// One cycle as the active controller saw it.
struct VetSample {
  flight_plugin_input in;
  flight_plugin_output applied;
};

// Binary file of samples: magic, count, records. Both sides are this build, so the layout is
// the same; the magic and the record size guard against a stale file.
std::string write_vet_samples(const std::string& path, const std::vector<VetSample>& samples);
std::string read_vet_samples(const std::string& path, std::vector<VetSample>& samples);

struct VetRequest {
  std::string program;       // flight-plugin-vet
  std::string plugin_path;
  std::string model_path;
  std::string params_yaml;
  double period_s = 0.002;
  int steps = 300;
  double step_budget_s = 0.0005;
  double max_thrust_n = 1e9;
  double timeout_s = 5.0;    // wall time for the whole child
  size_t memory_limit_mb = 512;
  std::vector<VetSample> samples;  // recent inputs; hover inputs are made up when empty
};

struct VetResult {
  bool ok = false;
  std::string reason;       // why refused; empty when ok
  double step_max_us = 0.0;
  double step_p99_us = 0.0;
  int steps = 0;
};

VetResult vet_in_child(const VetRequest& req);

}  // namespace flight::daemon
