#pragma once
// Starting the project's programs from tests: posix_spawnp with stdout and stderr in one file.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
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
