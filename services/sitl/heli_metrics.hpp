#pragma once
// Figures of a 2-DOF helicopter flight (seed 002): for every step of a pitch/yaw step file
// (lib/mission/attitude_steps.hpp), the stepped axis' overshoot, 10-90 % rise, settling to 2 % and
// IAE (control/step_metrics.hpp, the same routine as the in-process test), and the coupling: how
// far the other axis moved meanwhile; for every torque pulse, how far it pushed its axis. Plain
// data in, plain data out, so that tests can check it.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flight/mission/attitude_steps.hpp"

namespace flight::sitl {

struct AttitudeSample {
  double t_s;                 // since the step file started
  double pitch, yaw;          // truth, rad (pitch nose up)
  double ref_pitch, ref_yaw;  // the step file's reference at t_s
};

struct AxisStepMetrics {
  std::string name;   // "pitch@1.0s"
  std::string axis;   // pitch or yaw
  double t_s = 0, end_s = 0, size_rad = 0;
  double overshoot_pct = 0, rise_s = 0, settling_s = 0, iae = 0, final_rad = 0;
  bool settled = false;
  // Largest |other axis - its value at the step| over the window (-1: both axes stepped at once).
  double coupling_rad = 0;
};

struct PulseMetrics {
  std::string axis;
  double t_s = 0, amplitude_nm = 0;
  double peak_rad = 0;     // largest |axis - its value at the pulse| until the next step or the end
  double recovery_s = 0;   // from the pulse to the last time outside 2 % of the step in force (or 1 mrad)
};

// Each step's window runs from its time to the next step or torque pulse (whichever is first), so
// that a pulse is not counted as the step's settling; samples are taken every dt_s.
std::vector<AxisStepMetrics> attitude_step_metrics(const std::vector<AttitudeSample>& samples,
                                                   const mission::AttitudeSteps& steps, double dt_s, double band = 0.02);
std::vector<PulseMetrics> pulse_metrics(const std::vector<AttitudeSample>& samples, const mission::AttitudeSteps& steps);
nlohmann::json to_json(const AxisStepMetrics& m);
nlohmann::json to_json(const PulseMetrics& m);

// SVG: pitch and yaw against time, each against its reference, step times marked.
std::string write_attitude_plot(const std::string& path, const std::vector<AttitudeSample>& samples,
                                const std::vector<AxisStepMetrics>& steps, const std::string& title);

}  // namespace flight::sitl
