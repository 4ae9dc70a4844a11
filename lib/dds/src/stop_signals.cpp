#include "flight/dds/stop_signals.hpp"

#include <signal.h>
#include <sys/prctl.h>

#include <csignal>
#include <cstdlib>

namespace flight::dds {
namespace {
std::atomic<bool>* g_flag = nullptr;
void on_stop_signal(int) {
  if (g_flag) g_flag->store(true);
}
}  // namespace

void stop_on_signals(std::atomic<bool>& stop) {
  g_flag = &stop;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  if (const char* launcher = std::getenv(kStopWithParentEnv); launcher && *launcher) {
    char* end = nullptr;
    const long pid = std::strtol(launcher, &end, 10);
    if (end != launcher && *end == '\0' && pid > 0) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      // The launcher may have died before the line above: then nobody would ever send it.
      if (kill(static_cast<pid_t>(pid), 0) != 0) stop.store(true);
    }
  }
}

}  // namespace flight::dds
