#include "plugin_vetting.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

extern char** environ;

namespace flight::daemon {

namespace {
constexpr uint64_t kMagic = 0x31544556'54484c46ull;  // "FLHTVET1"

struct TempDir {
  std::string path;
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "flight-vet-XXXXXX").string();
    if (mkdtemp(tmpl.data())) path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove_all(path, ec);
  }
};

std::string fmt_double(double v) {
  char b[64];
  std::snprintf(b, sizeof(b), "%.9g", v);
  return b;
}
}  // namespace

std::string write_vet_samples(const std::string& path, const std::vector<VetSample>& samples) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  const uint64_t n = samples.size(), size = sizeof(VetSample);
  f.write(reinterpret_cast<const char*>(&kMagic), sizeof(kMagic));
  f.write(reinterpret_cast<const char*>(&size), sizeof(size));
  f.write(reinterpret_cast<const char*>(&n), sizeof(n));
  if (n) f.write(reinterpret_cast<const char*>(samples.data()), static_cast<std::streamsize>(n * size));
  return f ? std::string() : "cannot write " + path;
}

std::string read_vet_samples(const std::string& path, std::vector<VetSample>& samples) {
  std::ifstream f(path, std::ios::binary);
  uint64_t magic = 0, size = 0, n = 0;
  f.read(reinterpret_cast<char*>(&magic), sizeof(magic));
  f.read(reinterpret_cast<char*>(&size), sizeof(size));
  f.read(reinterpret_cast<char*>(&n), sizeof(n));
  if (!f || magic != kMagic || size != sizeof(VetSample) || n > 1'000'000) return path + ": not a sample file of this build";
  samples.resize(n);
  if (n) f.read(reinterpret_cast<char*>(samples.data()), static_cast<std::streamsize>(n * size));
  return f ? std::string() : path + ": truncated";
}

VetResult vet_in_child(const VetRequest& req) {
  VetResult r;
  TempDir dir;
  if (dir.path.empty()) {
    r.reason = "vetting: cannot create a temporary directory";
    return r;
  }
  const std::string samples = dir.path + "/samples.bin", params = dir.path + "/params.yaml";
  if (auto err = write_vet_samples(samples, req.samples); !err.empty()) {
    r.reason = "vetting: " + err;
    return r;
  }
  std::ofstream(params) << req.params_yaml;

  std::vector<std::string> args = {req.program,  "--plugin", req.plugin_path,         "--model",
                                   req.model_path, "--params", params,                "--samples",
                                   samples,      "--period", fmt_double(req.period_s), "--steps",
                                   std::to_string(req.steps), "--budget-us", fmt_double(req.step_budget_s * 1e6),
                                   "--max-thrust", fmt_double(req.max_thrust_n), "--memory-mb",
                                   std::to_string(req.memory_limit_mb)};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    r.reason = std::string("vetting: pipe: ") + std::strerror(errno);
    return r;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&fa, fds[1], STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // The child must not inherit the RT thread's mask or a blocked SIGKILL-able state oddity:
  // start it with the default signal mask.
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, req.program.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    r.reason = "vetting: cannot start " + req.program + ": " + std::strerror(rc);
    return r;
  }

  std::string out;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(req.timeout_s);
  bool timed_out = false;
  char buf[4096];
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int pr = poll(&p, 1, static_cast<int>(left.count()));
    if (pr < 0 && errno == EINTR) continue;
    if (pr <= 0) continue;
    const ssize_t n = read(fds[0], buf, sizeof(buf));
    if (n <= 0) break;  // EOF: the child is done (or died)
    if (out.size() < 65536) out.append(buf, static_cast<size_t>(n));
  }
  close(fds[0]);
  if (timed_out) kill(pid, SIGKILL);
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }

  // The last stage line says where a crash or a hang happened.
  std::string stage = "start", result_line;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("stage ", 0) == 0) stage = line.substr(6);
    if (line.rfind("result ", 0) == 0) result_line = line.substr(7);
  }
  if (timed_out) {
    r.reason = "vetting: no answer within " + fmt_double(req.timeout_s) + " s, stuck in " + stage + " (killed)";
    return r;
  }
  if (WIFSIGNALED(st)) {
    r.reason = "vetting: crashed in " + stage + " (signal " + std::to_string(WTERMSIG(st)) + ", " +
               strsignal(WTERMSIG(st)) + ")";
    return r;
  }
  if (result_line.rfind("ok", 0) == 0) {
    std::sscanf(result_line.c_str(), "ok steps=%d step_max_us=%lf step_p99_us=%lf", &r.steps, &r.step_max_us,
                &r.step_p99_us);
    r.ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
    if (!r.ok) r.reason = "vetting: the vetting program exited with " + std::to_string(WEXITSTATUS(st));
    return r;
  }
  if (result_line.rfind("refused ", 0) == 0) {
    r.reason = "vetting: " + result_line.substr(8);
    return r;
  }
  r.reason = "vetting: " + std::string(WIFEXITED(st) ? "exited with " + std::to_string(WEXITSTATUS(st)) : "ended") +
             " in " + stage + " without a result";
  return r;
}

}  // namespace flight::daemon
