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

// Fills out (times relative to the first state) and the report's coverage; the result may be
// short of kMinCoverage, which the caller judges. Returns an error only when nothing joins.
std::string join_on_time(std::vector<TimedState> states, std::vector<TimedRotors> commands,
                         std::vector<TimedRotors> speeds, FlightLog& out, SourceReport& report);

}  // namespace flight::modelfit
