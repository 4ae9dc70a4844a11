#pragma once
// flightctl's requests (ControlRequest), served one at a time on flightd's service thread. Each is
// checked here first (finite, in range, inside the fence, a mission file that loads and whose
// swaps vet), then handed to the control loop as a CommandEvent and answered from its typed
// result (ControlLoop::await_result); swaps go to the plugin manager, which answers when the
// swap has switched or been refused.
#include <deque>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "config.hpp"
#include "control_loop.hpp"
#include "flight/mission/attitude_steps.hpp"
#include "flight/mission/mission.hpp"
#include "flight/msg/ControlRequest.h"
#include "plugin_manager.hpp"

namespace flight::daemon {

class RequestServer {
 public:
  // Writes one ControlReply; called from the service thread and, for swaps, the manager's.
  using Reply = std::function<void(const msg::ControlRequest&, bool ok, const std::string& message)>;
  // The status of a snapshot as flightctl prints it.
  using StatusJson = std::function<nlohmann::json(const LoopSnapshot&)>;

  RequestServer(ControlLoop& loop, PluginManager& manager, const DaemonConfig& cfg, bool heli, Reply reply,
                StatusJson status_json)
      : loop_(loop), manager_(manager), cfg_(cfg), heli_(heli), reply_(std::move(reply)), status_json_(std::move(status_json)) {}

  void serve(const msg::ControlRequest& r);

 private:
  // Hands ev to the loop and waits for its result; the reply's text.
  std::string run_command(const CommandEvent& ev, CommandResult& res);

  ControlLoop& loop_;
  PluginManager& manager_;
  const DaemonConfig& cfg_;
  bool heli_;
  Reply reply_;
  StatusJson status_json_;
  // Missions and step files asked for: the loop holds raw pointers to them, so they are kept
  // for the process's life (a few kB each).
  std::deque<mission::Mission> missions_;
  std::deque<mission::AttitudeSteps> step_files_;
};

}  // namespace flight::daemon
