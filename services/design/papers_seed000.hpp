#pragma once
// Seed 000's numbers (Dong, Gu, Zhu, Ding) next to ours, for `flight-design papers`: the
// Ziegler-Nichols gains of the speed loop, the means of the identification Tables I-II, the
// ultimate gain and period of a P speed controller around the identified models with the exact
// 0.7 s delay, and the step responses of the paper's speed and position PIDs (eq. 15) on them.
//
// The loops (Fig. 4, eq. 12-16). The paper's printed R_C(s) = (s^2 + 1000 s) / (s^2 + 1000 s +
// 19000 Krp) is the rate loop's sensitivity, 0 at DC, so that its A_C would not follow a constant
// attitude at all; the rate loop it describes (Krp times C(s) = 19/(0.001 s + 1) onto an
// integrator, "Rate Loop") closes as R_C = 19000 Krp / (s^2 + 1000 s + 19000 Krp), and we use
// that: A_C = Kap R_C / (s + Kap R_C) with Krp = 10, Kap = 12 (about 12/(s + 12)).
// Speed: S (eq. 15) on A_C STF, STF = 11.7/(1.6 s + 1) e^(-0.7 s) (eq. 14); position: P on S_C / s.
#include <vector>

#include "flight/control/delay_loop.hpp"
#include "papers_seed002.hpp"

namespace flight::design {

struct Seed000Loops {
  control::TransferFunction attitude_closed;  // A_C(s)
  control::TransferFunction speed_plant;      // A_C(s) 11.7/(1.6 s + 1), the delay apart
  double delay_s = 0.7;
};
Seed000Loops seed000_loops(double krp = 10.0, double kap = 12.0);

// Unit-step responses, sampled every dt (the delay a whole number of dt), of the speed loop with
// the PID Kp (1 + 1/(Ti s) + Td s) and of the position loop with its PID around that speed loop.
std::vector<double> seed000_speed_step(double kp, double ti_s, double td_s, double dt, double t_end);
std::vector<double> seed000_position_step(double kps, double tis_s, double tds_s, double kpp, double tip_s, double tdp_s,
                                          double dt, double t_end);

std::vector<PaperRow> seed000_rows();

}  // namespace flight::design
