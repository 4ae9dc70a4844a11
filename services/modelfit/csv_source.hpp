#pragma once
// Reads a FlightLog from a CSV file (a header row, one sample per row) through a column map: a YAML
// file naming, for each stream, its columns and how to turn them into SI units and our frames.
//
//   time:        {column: t, scale: 1.0}                 # s after scaling; made relative to the first row
//   position:    {columns: [px, py, pz], scale: 1.0}     # world, z up, m
//   orientation: {columns: [qx, qy, qz, qw], order: xyzw}  # body -> world; or order: wxyz
//   velocity:    {columns: [vx, vy, vz], scale: 1.0}     # world, m/s
//   body_rates:  {columns: [wx, wy, wz], scale: 1.0}     # body FLU, rad/s
//   commands:    {columns: [m1, m4, m3, m2], gain: 0.028, offset: 426}  # rotor speed = gain x + offset, rad/s
//   rotor_speeds: {columns: [...], scale: 1.0, max: 10000}  # optional, rad/s; max: the most plausible
//   accelerometer: {columns: [ax, ay, az], scale: 1.0}   # optional: specific force, body FLU, m/s^2
//   gyro:        {columns: [gx, gy, gz], scale: 1.0}     # optional: body FLU, rad/s
//   battery_voltage: {column: vbat, scale: 1.0}          # optional, V
//   ground_height_m: 0.0                                 # optional; default: the first row's height
//
// The map is strict, as a typo must not silently drop a stream: an unknown key is refused, and so is
// a gain or scale that is zero or not finite. A cell that is empty or not a number ("", "n/a") is
// missing, never 0: a row missing a required value is skipped; a missing optional value is NaN.
// Rotor speeds beyond max, or a lone sample far from its neighbours (a spike), are rejected and
// interpolated from the samples around them; each such repair is counted in the report's warnings.
//
// Columns of commands and speeds are listed in the model's rotor order. Rows whose time does not
// increase (streams joined on time repeat rows) are dropped. A sample counts as airborne when every
// command is above offset and the vehicle is 3 cm above its ground height.
#include <string>

#include "flight_log.hpp"
#include "source_report.hpp"

namespace flight::modelfit {

std::string load_csv(const std::string& csv_path, const std::string& map_path, FlightLog& out, SourceReport& report);
std::string load_csv(const std::string& csv_path, const std::string& map_path, FlightLog& out);

}  // namespace flight::modelfit
