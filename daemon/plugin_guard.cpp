#include "plugin_guard.hpp"

#include <signal.h>

#include <cstdlib>

namespace flight::daemon {

namespace {
constexpr int kSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL};
}

PluginGuard::Frame& PluginGuard::frame() {
  static thread_local Frame f;
  return f;
}

void PluginGuard::on_signal(int sig) {
  Frame& fr = frame();
  if (fr.inside) {
    fr.inside = false;
    fr.caught = sig;
    siglongjmp(fr.env, 1);
  }
  // Not a plugin's: the crash it is, with the default action (core dump, status 128 + sig).
  signal(sig, SIG_DFL);
  raise(sig);
}

void PluginGuard::install() {
  struct sigaction sa {};
  sa.sa_handler = &PluginGuard::on_signal;
  sigemptyset(&sa.sa_mask);
  // NODEFER: the signal is not blocked while the handler runs, so that leaving it by siglongjmp
  // (which restores no mask) leaves the thread able to catch the next one. ONSTACK: a stack
  // overflow is caught on the alternate stack.
  sa.sa_flags = SA_NODEFER | SA_ONSTACK;
  for (int s : kSignals) sigaction(s, &sa, nullptr);
}

void PluginGuard::prepare_thread() {
  static thread_local bool done = false;
  if (done) return;
  stack_t st{};
  st.ss_size = 64 * 1024;
  st.ss_sp = std::malloc(st.ss_size);  // the thread's for its lifetime
  if (st.ss_sp && sigaltstack(&st, nullptr) == 0) done = true;
}

void PluginGuard::on_exit_inside() {
  Frame& fr = frame();
  if (!fr.inside) return;
  fr.inside = false;
  fr.caught = kExit;
  siglongjmp(fr.env, 1);
}

const char* PluginGuard::cause_name(int cause) {
  switch (cause) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case kExit: return "exit()";
  }
  return "?";
}

}  // namespace flight::daemon
