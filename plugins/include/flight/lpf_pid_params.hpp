#pragma once
// One LPF-PID axis (seed 002 eq. 19-20, lib/control/lpf_pid.hpp) read from a params sub-map, for
// the plugins that run it: lpf_pid on the quadrotor's axes, heli2dof_lpf_pid on the helicopter's.
// Keys absent from the map keep the given defaults; unusable gains throw with the section named.
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

#include "flight/control/lpf_pid.hpp"
#include "flight/plugin.hpp"

namespace flight::plugin {

inline control::LpfPidGains lpf_pid_gains(const YAML::Node& n, const char* section, control::LpfPidGains g) {
  g.kp = param(n, "kp", g.kp);
  g.ki = param(n, "ki", g.ki);
  g.kd = param(n, "kd", g.kd);
  g.n_s = param(n, "n_s", g.n_s);
  g.tf_s = param(n, "tf_s", g.tf_s);
  g.derivative_weight = param(n, "derivative_weight", g.derivative_weight);
  g.integral_limit = param(n, "integral_limit", g.integral_limit);
  g.output_limit = param(n, "output_limit", g.output_limit);
  if (const char* why = control::lpf_pid_gains_problem(g); *why)
    throw std::invalid_argument(std::string(section) + ": " + why);
  if (g.kp < 0.0 || g.ki < 0.0 || g.kd < 0.0)
    throw std::invalid_argument(std::string(section) + ": kp, ki and kd must be >= 0 for a stable loop");
  return g;
}

}  // namespace flight::plugin
