#pragma once
// Fault injection for the tests of what the recorder and flight-sitl notice (a loss DDS makes
// cannot be made on purpose): FLIGHT_RECORDER_LOSE=TOPIC:FROM[:COUNT] throws away COUNT samples
// (default 1; "all": every later one, a lost tail) of the channel named TOPIC from the FROM-th
// received (1-based), before the recorder has looked at them, as if they never arrived.
// FLIGHT_RECORDER_SLOW_US=N makes each delivery take N µs longer: a recorder on a loaded machine,
// far behind its publishers when the flight ends.
#include <cstdint>
#include <cstdlib>
#include <string>

namespace flight::recorder {

struct LossInjection {
  std::string topic;
  uint64_t from = 0, count = 0;  // count UINT64_MAX: to the end

  static LossInjection from_env() {
    LossInjection l;
    const char* env = std::getenv("FLIGHT_RECORDER_LOSE");
    if (!env) return l;
    const std::string s = env;
    const auto c1 = s.find(':');
    if (c1 == std::string::npos || c1 == 0) return l;
    const auto c2 = s.find(':', c1 + 1);
    l.from = std::strtoull(s.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1).c_str(), nullptr, 10);
    if (l.from == 0) return l;
    const std::string n = c2 == std::string::npos ? "1" : s.substr(c2 + 1);
    l.count = n == "all" ? UINT64_MAX : std::strtoull(n.c_str(), nullptr, 10);
    l.topic = s.substr(0, c1);
    return l;
  }
  [[nodiscard]] bool active_on(const std::string& channel_topic) const { return count > 0 && channel_topic == topic; }
  // nth: 1-based count of the samples received on the channel so far.
  [[nodiscard]] bool loses(uint64_t nth) const { return nth >= from && nth - from < count; }
};

inline uint64_t slow_delivery_us() {
  const char* env = std::getenv("FLIGHT_RECORDER_SLOW_US");
  return env ? std::strtoull(env, nullptr, 10) : 0;
}

}  // namespace flight::recorder
