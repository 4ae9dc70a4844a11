#pragma once
// The join of a real-time recording: states, commands and rotor speeds each come at their own
// times, with jitter, and their step numbers do not pair. A command or a speed applies from its
// timestamp until the next one (zero-order hold); the command of an interval between two states
// is the time-weighted mean of the commands held over it. A held value older than a few periods
// of its stream is not trusted: the intervals it would cover are left out, and so are the ones
// where the states themselves have a gap.
#include <string>
#include <vector>

#include "flight_log.hpp"
#include "source_report.hpp"

namespace flight::modelfit {

struct TimedState {
  double t = 0.0;
  Eigen::Vector3d p, v, w;
  Eigen::Quaterniond q;
  bool airborne = false;
  bool has_rotor = false;  // the simulator's truth carries the plant's rotor speeds
  Rotors rotor{};
};

struct TimedRotors {
  double t = 0.0;
  Rotors r{};
};

struct TimedImu {
  double t = 0.0;  // when measured
  Eigen::Vector3d accel = Eigen::Vector3d::Zero(), gyro = Eigen::Vector3d::Zero();
};

// Fills out (times relative to the first state) and the report's coverage; the result may be
// short of kMinCoverage, which the caller judges. Returns an error only when nothing joins.
// Each state gets the IMU sample nearest to it, if one is within a period and a half of the
// IMU's own: the IMU is read at a state's time, not held (a held specific force would be a
// stale one), and a state without one is left out. With too few such states (the threshold of
// the rotor speeds) the IMU is not used at all.
std::string join_on_time(std::vector<TimedState> states, std::vector<TimedRotors> commands,
                         std::vector<TimedRotors> speeds, std::vector<TimedImu> imu, FlightLog& out,
                         SourceReport& report);

}  // namespace flight::modelfit
