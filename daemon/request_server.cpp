#include "request_server.hpp"

#include <array>
#include <chrono>

#include <spdlog/spdlog.h>

#include "flight_core.hpp"
#include "safety_envelope.hpp"
#include "status_json.hpp"

namespace flight::daemon {

namespace fm = flight::msg;

std::string RequestServer::run_command(const CommandEvent& ev, CommandResult& res) {
  // 2 s: a cycle runs only when an estimate comes or the timer fires, and a loaded machine
  // delays both.
  const uint32_t id = loop_.push_command(ev);
  if (id == 0) return "control loop busy, try again";
  if (!loop_.await_result(id, std::chrono::seconds(2), res))
    return "no answer from the control loop within 2 s (is an estimate arriving?)";
  return res.text.text[0] ? std::string(res.text.text) : std::string(command_code_name(res.code));
}

void RequestServer::serve(const fm::ControlRequest& r) {
  const auto before = loop_.snapshot();
  CommandEvent ev;
  switch (r.kind()) {
    case fm::REQUEST_STATUS: {
      auto j = status_json_(before);
      j["rt"] = loop_.rt_message();
      j["dropped_outputs"] = loop_.dropped_outputs();
      reply_(r, true, j.dump());
      break;
    }
    case fm::REQUEST_STATS: {
      // Full histograms for `flightctl stats --hist`; "reset" starts a new measuring window.
      nlohmann::json j = status_json_(before);
      j["histograms"] = {{"wake_latency", histogram_to_json(before.wake_latency)},
                         {"cycle_time", histogram_to_json(before.cycle_time)},
                         {"input_age", histogram_to_json(before.input_age)},
                         {"sensor_to_actuator", histogram_to_json(before.sensor_to_actuator)},
                         {"mocap_transport", histogram_to_json(before.mocap_transport)}};
      j["rt"] = loop_.rt_message();
      j["dropped_outputs"] = loop_.dropped_outputs();
      if (r.argument() == "reset") {
        ev.kind = CommandEvent::reset_stats;
        CommandResult res;
        (void)run_command(ev, res);
        j["reset"] = res.ok;
      }
      reply_(r, true, j.dump());
      break;
    }
    case fm::REQUEST_ARM:
    case fm::REQUEST_DISARM:
    case fm::REQUEST_LAND:
    case fm::REQUEST_FOLLOW: {
      ev.kind = r.kind() == fm::REQUEST_ARM      ? CommandEvent::arm
                : r.kind() == fm::REQUEST_DISARM ? CommandEvent::disarm
                : r.kind() == fm::REQUEST_FOLLOW ? CommandEvent::follow
                                                 : CommandEvent::land;
      CommandResult res;
      const std::string what = run_command(ev, res);
      reply_(r, res.ok, what);
      break;
    }
    case fm::REQUEST_SETPOINT: {
      if (heli_) {
        reply_(r, false, "setpoint refused: a 2-DOF helicopter takes pitch/yaw references (a step file), not positions");
        break;
      }
      const std::array<double, 3> p{r.position_m()[0], r.position_m()[1], r.position_m()[2]};
      if (auto why = check_setpoint(p, r.yaw_rad()); !why.empty()) {
        reply_(r, false, why);
        break;
      }
      if (before.mode == Mode::disarmed || is_failsafe(before.mode)) {
        reply_(r, false, std::string("setpoint refused: vehicle is ") + mode_name(before.mode));
        break;
      }
      ev.kind = CommandEvent::setpoint;
      ev.position_m = p;
      ev.yaw_rad = r.yaw_rad();
      CommandResult res;
      const std::string what = run_command(ev, res);
      reply_(r, res.ok, res.ok ? "setpoint accepted" : what);
      break;
    }
    case fm::REQUEST_MISSION: {
      if (heli_) {
        flight::mission::AttitudeSteps st;
        if (auto e = flight::mission::AttitudeSteps::load(r.argument(), st); !e.empty()) {
          reply_(r, false, "mission refused (a heli2dof vehicle flies a pitch/yaw step file): " + e);
          break;
        }
        step_files_.push_back(std::move(st));
        ev.attitude_steps = &step_files_.back();
      } else {
        flight::mission::Mission m;
        if (auto e = flight::mission::Mission::load(r.argument(), m); !e.empty()) {
          reply_(r, false, "mission refused: " + e);
          break;
        }
        if (auto e = mission_points_outside_fence(m, cfg_.envelope); !e.empty()) {
          reply_(r, false, "mission refused: " + e);
          break;
        }
        if (auto e = manager_.prepare_mission(m); !e.empty()) {
          reply_(r, false, "mission refused: " + e);
          break;
        }
        missions_.push_back(std::move(m));
        ev.mission = &missions_.back();
      }
      ev.kind = CommandEvent::start_mission;
      CommandResult res;
      const std::string what = run_command(ev, res);
      reply_(r, res.ok, what);
      break;
    }
    case fm::REQUEST_SWAP: {
      const std::string arg = r.argument();
      const auto nl = arg.find('\n');
      const std::string name = arg.substr(0, nl);
      const std::string params = nl == std::string::npos ? std::string() : arg.substr(nl + 1);
      if (name.empty()) {
        reply_(r, false, "swap refused: no plugin named");
        break;
      }
      spdlog::info("swap to '{}' requested", name);
      manager_.request_swap(name, params, [this, r](const SwapOutcome& o) { reply_(r, o.ok, o.message); });
      break;
    }
    case fm::REQUEST_PLUGINS: reply_(r, true, manager_.plugins_json().dump()); break;
  }
}

}  // namespace flight::daemon
