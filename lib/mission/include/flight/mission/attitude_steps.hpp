#pragma once
// Pitch / yaw reference files for the 2-DOF helicopter (deploy/missions/heli2dof_steps.yaml):
// the step references of seed 002's study, and an optional torque pulse disturbance (its
// robustness test: amplitude 0.3, period 0.1 s).
//
//   name: heli2dof_steps
//   kind: attitude_steps
//   duration_s: 12
//   steps:                      # piecewise constant; each key holds until changed
//     - {t_s: 0, pitch_rad: 0, yaw_rad: 0}
//     - {t_s: 1, pitch_rad: 0.2}
//     - {t_s: 5, yaw_rad: 0.5}
//   disturbance:                # optional: torque added to the plant, N m
//     - {axis: pitch, start_s: 3, duration_s: 0.1, amplitude_nm: 0.3}
//
// Steps happen exactly at t_s (a step of the reference, as the paper's unit steps); times must
// increase. The simulator and the closed-loop tests read the same file.
#include <array>
#include <string>
#include <vector>

namespace flight::mission {

struct AttitudeStep {
  double t_s = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

struct TorquePulse {
  int axis = 0;  // 0 pitch, 1 yaw
  double start_s = 0.0, duration_s = 0.0, amplitude_nm = 0.0;
};

class AttitudeSteps {
 public:
  [[nodiscard]] static std::string load(const std::string& path, AttitudeSteps& out);
  [[nodiscard]] static std::string parse(const std::string& yaml_text, AttitudeSteps& out);

  // Reference at time t (before the first step: the first step's values).
  [[nodiscard]] AttitudeStep at(double t_s) const;
  // Disturbance torques [pitch, yaw] at time t, N m.
  [[nodiscard]] std::array<double, 2> disturbance(double t_s) const;

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] double duration_s() const { return duration_s_; }
  [[nodiscard]] const std::vector<AttitudeStep>& steps() const { return steps_; }
  [[nodiscard]] const std::vector<TorquePulse>& pulses() const { return pulses_; }

 private:
  std::string name_;
  double duration_s_ = 0.0;
  std::vector<AttitudeStep> steps_;  // every key filled in (held from the step before)
  std::vector<TorquePulse> pulses_;
};

}  // namespace flight::mission
