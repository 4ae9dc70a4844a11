#pragma once
// Ziegler-Nichols ultimate-gain rules (the classic table cited by seed 000, section IV):
//   P:   Kp = 0.5 Kcr
//   PI:  Kp = 0.45 Kcr, Ti = Tcr / 1.2
//   PID: Kp = 0.6 Kcr,  Ti = Tcr / 2,  Td = Tcr / 8
// Seed 000 measures Kcr = 0.4, Tcr = 2.5 for its speed loop and prints Kps = 0.24, Tis = 1.25,
// Tds = 0.31 (0.3125 rounded).
#include <string>

namespace flight::control {

enum class ZnType { p, pi, pid };

struct ZnGains {
  double kp = 0.0;
  double ti_s = 0.0;  // 0: no integral action
  double td_s = 0.0;
};

[[nodiscard]] ZnGains ziegler_nichols(double k_critical, double t_critical_s, ZnType type = ZnType::pid);
[[nodiscard]] bool parse_zn_type(const std::string& s, ZnType& out);

}  // namespace flight::control
