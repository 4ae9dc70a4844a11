#include "flight/control/identified_speed_loop.hpp"

#include <cmath>
#include <stdexcept>

namespace flight::control {

namespace {
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

const char* identified_speed_loop_problem(const IdentifiedSpeedLoop& l) {
  if (!positive(l.c_gain) || !positive(l.c_time_constant_s)) return "C(s) needs a positive gain and time constant";
  if (!positive(l.stf_gain) || !positive(l.stf_time_constant_s)) return "STF(s) needs a positive gain and time constant";
  if (!(std::isfinite(l.stf_delay_s) && l.stf_delay_s >= 0.0)) return "STF(s)'s delay must be >= 0";
  if (!positive(l.krp) || !positive(l.kap)) return "Krp and Kap must be positive";
  return "";
}

TransferFunction attitude_closed_loop(const IdentifiedSpeedLoop& l) {
  const double k = l.c_gain * l.krp / l.c_time_constant_s;
  return {{l.kap * k}, {1.0, 1.0 / l.c_time_constant_s, k, l.kap * k}};
}

TransferFunction speed_plant(const IdentifiedSpeedLoop& l) {
  const TransferFunction a = attitude_closed_loop(l);
  return {poly_mul(a.num, {l.stf_gain}), poly_mul(a.den, {l.stf_time_constant_s, 1.0})};
}

IdentifiedDesign design_speed_pid(const IdentifiedSpeedLoop& l, ZnType type) {
  if (const char* bad = identified_speed_loop_problem(l); *bad) throw std::invalid_argument(bad);
  IdentifiedDesign d;
  d.ultimate = ultimate_gain(speed_plant(l), l.stf_delay_s);
  if (!d.ultimate.found || !positive(d.ultimate.gain) || !positive(d.ultimate.period_s))
    throw std::invalid_argument("the identified speed loop never reaches -180 degrees: no ultimate gain");
  d.gains = ziegler_nichols(d.ultimate.gain, d.ultimate.period_s, type);
  return d;
}

}  // namespace flight::control
