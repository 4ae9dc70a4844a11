// Time and peak memory of a diagnosis against the recording's length: one synthetic closed-loop
// flight of the given duration (500 Hz, rotor drag in the truth plant), diagnosed once.
//   modelfit_bench SECONDS   -> prints "seconds samples diagnose_s peak_rss_mb named"
// One process per length, so that the peak RSS is that length's own (bench_modelfit.sh runs them).
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "diagnose.hpp"
#include "synthetic_flight.hpp"

int main(int argc, char** argv) {
  flight::modelfit::keep_freed_memory();  // as flight-fit does
  const double seconds = argc > 1 ? std::atof(argv[1]) : 30.0;
  flight::model::VehicleModel truth;
  truth.effects.rotor_drag = {true, 0.4, 0.4, 0.2};
  flight::modelfit::test::SyntheticOptions so;
  so.duration_s = seconds;
  const auto log = flight::modelfit::test::synthetic_flight(truth, so);
  flight::modelfit::Diagnosis d;
  const auto t0 = std::chrono::steady_clock::now();
  const auto err = flight::modelfit::diagnose(log, flight::model::VehicleModel{}, {}, d);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!err.empty()) return std::fprintf(stderr, "%s\n", err.c_str()), 1;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::string named;
  for (const auto& e : d.effects) named += e.name + " ";
  std::printf("%.0f %zu %.2f %.1f %s\n", seconds, log.size(), dt, static_cast<double>(ru.ru_maxrss) / 1024.0,
              named.empty() ? "-" : named.c_str());
  return 0;
}
