#pragma once
// Per-phase tracking figures of a flight: the truth position against the reference flightd was
// tracking, split by mission item. Plain data in, plain data out, so that tests can check it.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flight::sitl {

struct Sample {
  double t_s;                       // since the mission started
  std::array<double, 3> position;   // truth
  std::array<double, 3> reference;  // what flightd was tracking at that time
  int phase;                        // mission item index, -1 outside
  std::array<double, 3> estimate;   // the state estimate flightd used
  bool has_estimate;
  double rotor_dev_radps = 0.0;     // control effort: RMS over the rotors of (speed - hover speed)
};

struct PhaseMetrics {
  std::string name;
  std::string type;
  double start_s = 0, end_s = 0;
  int samples = 0;
  double rms_m = 0, max_m = 0;
  double estimate_rms_m = 0;  // estimate against truth: how much of the error is the estimator's
  // Control effort: RMS over the phase of the rotors' speed deviation from hover, rad/s. What a
  // controller spends on tracking and on noise (a stiff loop on noisy poses pays here).
  double effort_rms_radps = 0;
  // Steps (goto items): along the step direction, relative to the step size.
  bool is_step = false;
  double step_size_m = 0, overshoot_pct = 0, settling_s = 0;
  bool settled = false;
};

struct PhaseInfo {
  std::string name, type;
};

// settle_band: fraction of the step size that counts as settled (0.05: 5 %).
std::vector<PhaseMetrics> phase_metrics(const std::vector<Sample>& samples, const std::vector<PhaseInfo>& phases,
                                        double settle_band = 0.05);
nlohmann::json to_json(const PhaseMetrics& m);

}  // namespace flight::sitl
