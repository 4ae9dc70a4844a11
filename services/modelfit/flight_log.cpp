#include "flight_log.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace flight::modelfit {

std::string FlightLog::check() const {
  const size_t n = t.size();
  if (n < 10) return "the recording has fewer than 10 samples";
  if (position.size() != n || velocity.size() != n || attitude.size() != n || omega.size() != n ||
      command.size() != n || airborne.size() != n || (!speed.empty() && speed.size() != n) ||
      (!accel.empty() && accel.size() != n) || (!gyro.empty() && gyro.size() != n) ||
      (!battery_v.empty() && battery_v.size() != n))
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
  cut(accel, o.accel);
  cut(gyro, o.gyro);
  cut(battery_v, o.battery_v);
  o.rotors = rotors;
  for (const size_t k : flight_starts)
    if (k >= from && k < to) o.flight_starts.push_back(k - from);
  if (!o.flight_starts.empty() && o.flight_starts.front() != 0) o.flight_starts.insert(o.flight_starts.begin(), 0);
  if (o.flight_starts.size() == 1) o.flight_starts.clear();
  return o;
}

bool FlightLog::starts_flight(size_t k) const {
  return k > 0 && std::binary_search(flight_starts.begin(), flight_starts.end(), k);
}

size_t FlightLog::flight_of(size_t k) const {
  if (flight_starts.empty()) return 0;
  return static_cast<size_t>(std::upper_bound(flight_starts.begin(), flight_starts.end(), k) - flight_starts.begin()) - 1;
}

FlightLog join(const std::vector<FlightLog>& flights, double gap_s) {
  if (flights.size() == 1) return flights.front();
  FlightLog o;
  bool speeds = !flights.empty(), accel = speeds, gyro = speeds, battery = speeds;
  for (const auto& f : flights) {
    speeds = speeds && f.has_speed();
    accel = accel && !f.accel.empty();
    gyro = gyro && !f.gyro.empty();
    battery = battery && !f.battery_v.empty();
    if (f.rotors > 0) o.rotors = o.rotors > 0 ? std::min(o.rotors, f.rotors) : f.rotors;  // what every flight drives
  }
  double shift = 0.0;
  for (const auto& f : flights) {
    if (f.t.empty()) continue;
    if (!o.t.empty()) shift = o.t.back() + gap_s - f.t.front();
    o.flight_starts.push_back(o.t.size());
    for (const double t : f.t) o.t.push_back(t + shift);
    auto append = [](const auto& v, auto& out) { out.insert(out.end(), v.begin(), v.end()); };
    append(f.position, o.position);
    append(f.velocity, o.velocity);
    append(f.attitude, o.attitude);
    append(f.omega, o.omega);
    append(f.command, o.command);
    append(f.airborne, o.airborne);
    if (speeds) append(f.speed, o.speed);
    if (accel) append(f.accel, o.accel);
    if (gyro) append(f.gyro, o.gyro);
    if (battery) append(f.battery_v, o.battery_v);
  }
  if (o.flight_starts.size() == 1) o.flight_starts.clear();
  return o;
}

}  // namespace flight::modelfit
