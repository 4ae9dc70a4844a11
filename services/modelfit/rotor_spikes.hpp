#pragma once
// Rotor-speed spikes: an ESC or a logger now and then reports a speed no motor can reach (a
// bit error, a counter wrap: 6e6 rad/s among 2000 rad/s ones). Fed to the fit, one such sample
// outweighs the whole flight. A sample is rejected when it is not finite, beyond the plausible
// maximum, or far from the median of its neighbours while they agree with each other; rejected
// samples are interpolated from the nearest kept ones.
#include <cstddef>
#include <vector>

#include "flight_log.hpp"

namespace flight::modelfit {

inline constexpr double kDefaultMaxRotorSpeed_radps = 10000.0;  // ~95 000 rpm: beyond any propeller

// Repairs speed[k][0..rotors) in place; returns how many samples were rejected (for each rotor,
// summed). All samples of a rotor rejected: they are left as they are, and counted.
size_t reject_rotor_spikes(std::vector<Rotors>& speed, int rotors, double max_radps);

}  // namespace flight::modelfit
