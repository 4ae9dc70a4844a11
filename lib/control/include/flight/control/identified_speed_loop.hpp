#pragma once
// Seed 000's design path from identified transfer functions (eq. 11-16): the rate loop closes a
// P gain Krp around the identified motor-and-rate response C(s) = Kc / (tc s + 1) and an
// integrator (rate -> angle), the attitude loop a P gain Kap around that, and the speed loop sees
// the closed attitude loop A_C(s) in series with the identified STF(s) = Ks e^(-L s) / (ts s + 1).
// The Ziegler-Nichols experiment on that speed loop (a P gain raised until it oscillates) is
// done on the model, with the exact delay, instead of in flight; its (Kcr, Tcr) give the speed
// PID. With the paper's numbers (Kc 19, tc 0.001 s, Ks 11.7, ts 1.6 s, L 0.7 s, Krp 10, Kap 12)
// this gives Kcr 0.337, Tcr 2.68 s, where the paper measured 0.4 and 2.5 s in flight.
// Design-time code: it allocates.
#include "flight/control/delay_loop.hpp"
#include "flight/control/siso_loop.hpp"
#include "flight/control/ziegler_nichols.hpp"

namespace flight::control {

struct IdentifiedSpeedLoop {
  double c_gain = 19.0, c_time_constant_s = 0.001;                         // C(s), Table I
  double stf_gain = 11.7, stf_time_constant_s = 1.6, stf_delay_s = 0.7;   // STF(s), Table II
  double krp = 10.0, kap = 12.0;  // the rate and attitude gains the identification flew with
};

// Empty if usable, else what is wrong.
const char* identified_speed_loop_problem(const IdentifiedSpeedLoop& l);

// A_C(s) = Kap k / (s^3 + s^2 / tc + k s + Kap k), k = Kc Krp / tc.
TransferFunction attitude_closed_loop(const IdentifiedSpeedLoop& l);
// A_C(s) Ks / (ts s + 1); the delay is l.stf_delay_s.
TransferFunction speed_plant(const IdentifiedSpeedLoop& l);

struct IdentifiedDesign {
  UltimatePoint ultimate;  // found = false: the loop never reaches -180 degrees
  ZnGains gains;
};
// Throws std::invalid_argument when the numbers are unusable or no ultimate point exists.
IdentifiedDesign design_speed_pid(const IdentifiedSpeedLoop& l, ZnType type = ZnType::pid);

}  // namespace flight::control
