#pragma once
// A plugin that crashes (SIGSEGV, SIGBUS, SIGFPE, SIGILL) or calls exit() inside a call the RT
// thread makes must not take the vehicle down with flightd. The RT thread makes every plugin call
// through run(): a crash signal raised on that thread while it is inside run() returns there as
// `false` (the handler leaves by siglongjmp, on an alternate stack so that a stack overflow is
// caught too), and so does an exit() (on_exit_inside() below, from flightd's atexit handler, which
// glibc runs before anything is torn down when it is the last one registered). The core then
// never calls a plugin again: the fallback controller lands the vehicle, and flightd exits
// non-zero afterwards so that its unit restarts it clean.
//
// What this does not catch, and why it is still worth it: a plugin that corrupts flightd's own
// memory before it crashes, or calls _exit(). Those end the process (status non-zero), as they
// would without the guard. Running plugins out of process would catch them too, at the price of
// a context switch each way in every cycle; this keeps the cycle as it is (a sigsetjmp without the
// signal mask, tens of nanoseconds) and covers the failures plugins actually have.
#include <csetjmp>

namespace flight::daemon {

class PluginGuard {
 public:
  // Process-wide, once, before any guarded call: the crash signals' handlers. Crashes outside a
  // guarded call keep their default action (the process dies with the signal, status 128 + n).
  static void install();
  // Per thread that makes guarded calls: its alternate signal stack (so a stack overflow can be
  // caught). [non-rt: call before the loop]
  static void prepare_thread();

  // [rt] Calls f(); false if it crashed or called exit(). Not reentrant.
  template <typename F>
  static bool run(F&& f) {
    Frame& fr = frame();
    fr.caught = 0;
    if (sigsetjmp(fr.env, 0) != 0) {  // 0: no signal mask saved, no system call per cycle
      fr.inside = false;
      return false;
    }
    fr.inside = true;
    f();
    fr.inside = false;
    return true;
  }
  // What stopped the last call that returned false: a signal number, or kExit.
  static int last_cause() { return frame().caught; }
  static constexpr int kExit = -1;
  static const char* cause_name(int cause);

  // From flightd's atexit handler: if this thread is inside a guarded call, leaves it (never
  // returns); otherwise returns and the exit goes on.
  static void on_exit_inside();

 private:
  struct Frame {
    sigjmp_buf env;
    volatile bool inside = false;
    volatile int caught = 0;
  };
  static Frame& frame();
  static void on_signal(int sig);
};

}  // namespace flight::daemon
