#pragma once
// A FlightLog written as a CSV with a column map, for the tests of the CSV path. Commands are
// written in rad/s (gain 1), with the IMU and battery columns a real logger adds.
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "flight_log.hpp"

namespace flight::modelfit::test {

// edit(row, column, text) may replace a cell's text before it is written.
using CellEdit = std::function<void(size_t row, const std::string& column, std::string& text)>;

inline const char* kCsvColumns =
    "t,px,py,pz,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz,m1,m2,m3,m4,w1,w2,w3,w4,ax,ay,az,gx,gy,gz,vbat";

inline void write_csv(const FlightLog& log, const std::string& path, size_t rows = 0, const CellEdit& edit = {}) {
  std::ofstream f(path);
  f.precision(12);
  f << kCsvColumns << '\n';
  std::vector<std::string> names;
  for (std::string s = kCsvColumns; !s.empty();) {
    const auto c = s.find(',');
    names.push_back(s.substr(0, c));
    s = c == std::string::npos ? "" : s.substr(c + 1);
  }
  if (rows == 0 || rows > log.size()) rows = log.size();
  for (size_t k = 0; k < rows; ++k) {
    const auto& q = log.attitude[k];
    // Without a recorded IMU, a resting accelerometer's reading: right only in hover, and the
    // diagnosis would take it for the force.
    const bool imu = log.accel.size() == log.size() && log.gyro.size() == log.size();
    const Eigen::Vector3d f_body = imu ? log.accel[k] : Eigen::Vector3d(q.conjugate() * Eigen::Vector3d(0, 0, 9.81));
    const Eigen::Vector3d gyro = imu ? log.gyro[k] : log.omega[k];
    const std::vector<double> v = {log.t[k],          log.position[k].x(), log.position[k].y(), log.position[k].z(),
                                   q.x(),             q.y(),               q.z(),               q.w(),
                                   log.velocity[k].x(), log.velocity[k].y(), log.velocity[k].z(), log.omega[k].x(),
                                   log.omega[k].y(),  log.omega[k].z(),    log.command[k][0],   log.command[k][1],
                                   log.command[k][2], log.command[k][3],   log.speed[k][0],     log.speed[k][1],
                                   log.speed[k][2],   log.speed[k][3],     f_body.x(),          f_body.y(),
                                   f_body.z(),        gyro.x(),            gyro.y(),            gyro.z(),
                                   16.0 - 0.01 * log.t[k]};
    for (size_t i = 0; i < v.size(); ++i) {
      std::ostringstream cell;
      cell.precision(12);
      cell << v[i];
      std::string text = cell.str();
      if (edit) edit(k, names[i], text);
      f << (i ? "," : "") << text;
    }
    f << '\n';
  }
}

// The column map of write_csv's columns; `extra` is appended as it is (more keys, or a bad one).
inline std::string column_map(int command_columns = 4, bool optional_streams = true, const std::string& extra = "") {
  std::string m =
      "time: {column: t}\n"
      "position: {columns: [px, py, pz]}\n"
      "orientation: {columns: [qx, qy, qz, qw], order: xyzw}\n"
      "velocity: {columns: [vx, vy, vz]}\n"
      "body_rates: {columns: [wx, wy, wz]}\n"
      "commands: {columns: [";
  for (int i = 1; i <= command_columns; ++i) m += (i > 1 ? ", m" : "m") + std::to_string(i);
  m += "], gain: 1.0, offset: 0.0}\n";
  if (optional_streams)
    m += "rotor_speeds: {columns: [w1, w2, w3, w4]}\n"
         "accelerometer: {columns: [ax, ay, az]}\n"
         "gyro: {columns: [gx, gy, gz]}\n"
         "battery_voltage: {column: vbat}\n";
  return m + extra;
}

inline void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace flight::modelfit::test
