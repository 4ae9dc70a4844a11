#pragma once
// Starting the project's programs from tests: posix_spawnp with stdout and stderr in one file.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>
#include <iterator>
#include <string>
#include <vector>

extern char** environ;

namespace flight::test {

// Returns the child's pid, or -1 when it could not be started. A project program started so
// stops when the test process dies (FLIGHT_STOP_WITH_PARENT, flight/dds/stop_signals.hpp): a test
// that crashes or is killed at its timeout leaves nothing running.
inline pid_t spawn(const std::vector<std::string>& argv, const std::string& out_path) {
  setenv("FLIGHT_STOP_WITH_PARENT", std::to_string(getpid()).c_str(), 1);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, argv[0].c_str(), &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// What /proc/PID/stat says of a process: "pid (comm) state ppid ...". comm may hold spaces and
// parentheses, so it ends at the last ')'. Empty comm and state 0 when the process is gone.
struct ProcStat {
  std::string comm;
  char state = 0;
  long ppid = 0;
};
inline ProcStat proc_stat(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  const std::string stat((std::istreambuf_iterator<char>(f)), {});
  ProcStat p;
  const auto open_paren = stat.find('('), close_paren = stat.rfind(')');
  if (open_paren == std::string::npos || close_paren == std::string::npos) return p;
  if (std::sscanf(stat.c_str() + close_paren + 1, " %c %ld", &p.state, &p.ppid) != 2) return ProcStat{};
  p.comm = stat.substr(open_paren + 1, close_paren - open_paren - 1);
  return p;
}

// The processes whose parent is `parent` (zombies included).
inline std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(name));
    if (proc_stat(pid).ppid == parent) out.push_back(pid);
  }
  return out;
}

// The pid of `parent`'s child whose program is `name` (its comm, at most 15 characters), or -1.
inline pid_t child_named(pid_t parent, const std::string& name) {
  for (const pid_t c : children_of(parent))
    if (proc_stat(c).comm == name.substr(0, 15)) return c;
  return -1;
}

// A process's state letter (R, S, T for stopped, Z, ...), or 0 when it is gone.
inline char process_state(pid_t pid) { return proc_stat(pid).state; }

inline std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// Runs a program to its end: its exit code (-1 when it did not exit normally) and its output.
struct RunResult {
  int code;
  std::string out;
};
inline RunResult run(const std::vector<std::string>& argv, const std::string& out_path) {
  const pid_t p = spawn(argv, out_path);
  if (p < 0) return {-1, "cannot start " + argv[0]};
  int st = 0;
  waitpid(p, &st, 0);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(out_path)};
}

// SIGTERM to every process of a stack, up to 5 s each to end, then SIGKILL.
inline void stop_all(const std::vector<pid_t>& pids) {
  for (pid_t p : pids) kill(p, SIGTERM);
  for (pid_t p : pids) {
    int st = 0;
    for (int i = 0; i < 100 && waitpid(p, &st, WNOHANG) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (waitpid(p, &st, WNOHANG) == 0) {
      kill(p, SIGKILL);
      waitpid(p, &st, 0);
    }
  }
}

}  // namespace flight::test
