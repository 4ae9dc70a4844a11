#include "flight_log.hpp"

#include <cmath>
#include <string>

namespace flight::modelfit {

std::string FlightLog::check() const {
  const size_t n = t.size();
  if (n < 10) return "the recording has fewer than 10 samples";
  if (position.size() != n || velocity.size() != n || attitude.size() != n || omega.size() != n ||
      command.size() != n || airborne.size() != n || (!speed.empty() && speed.size() != n))
    return "the recorded streams do not have the same number of samples";
  for (size_t k = 1; k < n; ++k)
    if (!(t[k] > t[k - 1])) return "time does not increase at sample " + std::to_string(k);
  for (size_t k = 0; k < n; ++k)
    if (!position[k].allFinite() || !velocity[k].allFinite() || !omega[k].allFinite() ||
        !attitude[k].coeffs().allFinite())
      return "non-finite state at sample " + std::to_string(k);
  return {};
}

FlightLog FlightLog::slice(size_t from, size_t to) const {
  FlightLog o;
  auto cut = [&](const auto& v, auto& out) {
    if (!v.empty()) out.assign(v.begin() + static_cast<std::ptrdiff_t>(from), v.begin() + static_cast<std::ptrdiff_t>(to));
  };
  cut(t, o.t);
  cut(position, o.position);
  cut(velocity, o.velocity);
  cut(attitude, o.attitude);
  cut(omega, o.omega);
  cut(command, o.command);
  cut(speed, o.speed);
  cut(airborne, o.airborne);
  return o;
}

}  // namespace flight::modelfit
