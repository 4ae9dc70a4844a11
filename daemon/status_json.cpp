#include "status_json.hpp"

namespace flight::daemon {

const char* flight_mode_name(flight::msg::FlightMode m) {
  switch (m) {
    case flight::msg::MODE_DISARMED: return "disarmed";
    case flight::msg::MODE_ARMED_IDLE: return "armed_idle";
    case flight::msg::MODE_POSITION: return "position";
    case flight::msg::MODE_MISSION: return "mission";
    case flight::msg::MODE_FAILSAFE_DESCEND: return "failsafe";
    case flight::msg::MODE_FOLLOW: return "follow";
    case flight::msg::MODE_MOCAP_LOST_HOLD: return "mocap_lost_hold";
    case flight::msg::MODE_SETPOINT_LOST_HOVER: return "setpoint_lost_hover";
    case flight::msg::MODE_SETPOINT_LOST_EXTRAPOLATE: return "setpoint_lost_extrapolate";
    case flight::msg::MODE_FAILSAFE_LAND: return "failsafe_land";
    case flight::msg::MODE_FALLBACK: return "fallback";
  }
  return "?";
}

namespace {
template <size_t N>
std::string text(const std::array<char, N>& a) {
  size_t n = 0;
  while (n < N && a[n] != '\0') ++n;
  return std::string(a.data(), n);
}
nlohmann::json timing(const flight::msg::LoopTiming& t) {
  return {{"count", t.count()}, {"p50_us", t.p50_us()}, {"p99_us", t.p99_us()}, {"p999_us", t.p999_us()}, {"max_us", t.max_us()}};
}
}  // namespace

nlohmann::json histogram_to_json(const flight::rt::LatencyHistogram& h) {
  nlohmann::json buckets = nlohmann::json::array();
  for (int b = 0; b < flight::rt::LatencyHistogram::kBuckets; ++b)
    if (h.counts()[b] > 0) buckets.push_back({flight::rt::LatencyHistogram::upper_us(b), h.counts()[b]});
  return {{"count", h.count()}, {"p50_us", h.quantile_us(0.5)}, {"p99_us", h.quantile_us(0.99)},
          {"p999_us", h.quantile_us(0.999)}, {"max_us", h.max_us()}, {"buckets", buckets}};
}

nlohmann::json status_to_json(const flight::msg::ControllerStatus& s) {
  return {{"stamp_ns", s.stamp_ns()},
          {"step", s.step()},
          {"armed", s.armed()},
          {"mode", flight_mode_name(s.mode())},
          {"controller", text(s.controller())},
          {"mission_phase", s.mission_phase()},
          {"mission_complete", s.mission_complete()},
          {"cycles", s.cycles()},
          {"overruns", s.overruns()},
          {"estimate_rejected", s.estimate_rejected()},
          {"plugin_errors", s.plugin_errors()},
          {"ground_setpoint_rejected", s.ground_setpoint_rejected()},
          {"trigger_timeouts", s.trigger_timeouts()},
          {"fallbacks", s.fallbacks()},
          {"wake_latency", timing(s.wake_latency())},
          {"cycle_time", timing(s.cycle_time())},
          {"input_age", timing(s.input_age())},
          {"sensor_to_actuator", timing(s.sensor_to_actuator())},
          {"mocap_transport", timing(s.mocap_transport())},
          {"last_event", text(s.last_event())}};
}

}  // namespace flight::daemon
