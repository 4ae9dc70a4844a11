#include "flight/dds/stop_signals.hpp"

#include <csignal>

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
}

}  // namespace flight::dds
