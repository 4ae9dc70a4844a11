#include "process_group.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <thread>

#include "flight/dds/wait.hpp"

extern char** environ;

namespace flight::sitl {

std::string ProcessGroup::spawn(const std::string& name, const std::vector<std::string>& argv,
                                const std::string& log_path) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return "cannot start " + argv[0] + ": " + std::strerror(rc);
  children_.push_back({name, pid, log_path});
  return {};
}

const Child* ProcessGroup::poll() {
  const Child* first = nullptr;
  for (auto& c : children_) {
    if (c.exited) continue;
    int st = 0;
    if (waitpid(c.pid, &st, WNOHANG) == c.pid) {
      c.exited = true;
      c.status = st;
      if (!first) first = &c;
    }
  }
  return first;
}

std::vector<std::string> ProcessGroup::stop(double grace_s) {
  for (auto& c : children_)
    if (!c.exited) kill(c.pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  while (std::chrono::steady_clock::now() < deadline) {
    poll();
    bool all = true;
    for (auto& c : children_) all = all && c.exited;
    if (all) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::vector<std::string> killed;
  for (auto& c : children_) {
    if (c.exited) continue;
    kill(c.pid, SIGKILL);
    waitpid(c.pid, &c.status, 0);
    c.exited = true;
    killed.push_back(c.name);
  }
  return killed;
}

std::string describe_exit(int st) {
  if (WIFEXITED(st)) return "exited with code " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st)) return std::string("killed by signal ") + strsignal(WTERMSIG(st));
  return "ended";
}

std::string tail_of(const std::string& path, int lines) {
  std::ifstream f(path);
  std::deque<std::string> last;
  std::string l;
  while (std::getline(f, l)) {
    last.push_back(l);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string out;
  for (const auto& x : last) out += "    " + x + "\n";
  return out;
}

void keep_logs_of_stalled_start(const ProcessGroup& group, int n) {
  for (const Child& c : group.children()) std::rename(c.log_path.c_str(), (c.log_path + ".stalled-" + std::to_string(n)).c_str());
}

void end_stalled_start(std::initializer_list<ProcessGroup*> groups, int n, const std::function<int()>& matched,
                       const std::atomic<bool>& stop) {
  for (ProcessGroup* g : groups) g->stop();
  for (ProcessGroup* g : groups) {
    keep_logs_of_stalled_start(*g, n);
    g->forget();
  }
  flight::dds::wait_until([&] { return matched() == 0; }, std::chrono::seconds(5), &stop);
  std::this_thread::sleep_for(std::chrono::seconds(2));
}

bool move_to_fresh_domain(std::unique_ptr<dds::Participant>& participant, const std::string& name,
                          std::unique_ptr<dds::DomainLease>& lease, int& domain, ProcessList& procs,
                          const std::function<void()>& close_readers, const std::function<bool()>& open_readers,
                          std::string& err) {
  auto next = std::make_unique<dds::DomainLease>(10, 39);
  if (next->domain() < 0) return true;
  close_readers();
  participant.reset();
  lease = std::move(next);
  domain = lease->domain();
  const std::string d = std::to_string(domain);
  setenv("FLIGHT_DOMAIN_ID", d.c_str(), 1);
  for (auto& [proc, args] : procs)
    for (size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == "--domain") args[i + 1] = d;
  participant = dds::Participant::create(domain, name, err);
  return participant && open_readers();
}

std::string failure_report(const ProcessGroup& group, const Child& failed, int lines) {
  std::string out = failed.name + " " + describe_exit(failed.status) + "; its log ends:\n" + tail_of(failed.log_path, lines);
  for (const Child& c : group.children()) {
    if (&c == &failed) continue;
    out += "  " + c.name + "'s log ends:\n" + tail_of(c.log_path, 3);
  }
  return out;
}

std::string running_report(const ProcessGroup& group, int lines) {
  std::string out;
  const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
  for (const Child& c : group.children()) {
    if (c.exited) continue;
    const std::string proc = "/proc/" + std::to_string(c.pid);
    std::string stat, wchan;
    std::getline(std::ifstream(proc + "/stat"), stat);
    std::getline(std::ifstream(proc + "/wchan"), wchan);
    // /proc/PID/stat: "pid (comm) state ..."; utime and stime are the 11th and 12th fields
    // after the state. comm may hold spaces, so the fields are counted from its ')'.
    char state = '?';
    double cpu_s = -1.0;
    if (const auto close = stat.rfind(')'); close != std::string::npos && close + 2 < stat.size()) {
      std::istringstream rest(stat.substr(close + 2));
      std::string field;
      for (int i = 0; i < 13 && rest >> field; ++i) {
        if (i == 0) state = field[0];
        if (i == 11) cpu_s = std::strtod(field.c_str(), nullptr) / tick;
        if (i == 12) cpu_s += std::strtod(field.c_str(), nullptr) / tick;
      }
    }
    char head[256];
    std::snprintf(head, sizeof head, "  %s (pid %d) is still running: state %c, %.1f s of CPU, waiting in %s; ", c.name.c_str(),
                  static_cast<int>(c.pid), state, cpu_s, wchan.empty() || wchan == "0" ? "-" : wchan.c_str());
    const std::string tail = tail_of(c.log_path, lines);
    out += head + (tail.empty() ? std::string("its log is empty\n") : "its log ends:\n" + tail);
  }
  return out;
}

}  // namespace flight::sitl
