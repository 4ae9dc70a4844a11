#pragma once
// What a flightd leaves behind while the vehicle is armed, for the flightd its service manager
// starts after a crash: that the vehicle was flying, and from where (the arming point is the
// ground reference a landing needs; the new process cannot learn it from the estimate once the
// vehicle is in the air). The new flightd takes over in the fallback controller and lands
// (FlightCore::set_resume). The file lives under /run (tmpfs, gone at reboot; the unit keeps it
// across restarts with RuntimeDirectoryPreserve=restart).
//
// Written by the service thread only, never by the RT thread: tmp file and rename, so that a
// reader sees the old state or the new one, never half a file.
#include <array>
#include <cstdint>
#include <string>
#include <utility>

namespace flight::daemon {

struct ResumeState {
  std::array<double, 3> origin_m{};  // where the vehicle was armed
  int64_t written_ns = 0;            // CLOCK_MONOTONIC (one clock for every process of a boot)
  std::string boot_id;               // /proc/sys/kernel/random/boot_id when written
  std::string mode;                  // the mode it was in, for the event that reports the resume
  std::string controller;            // the active controller's name, likewise
};

// What reading the file found. `none`: no file (the previous flightd stopped on the ground, or
// this is the first start). `ignored`: a file that must not be trusted (why says why: too old,
// another boot, malformed, non-finite); the vehicle starts disarmed as without one.
struct ResumeRead {
  enum class Outcome { none, resume, ignored } outcome = Outcome::none;
  ResumeState state;
  std::string why;
};

// This boot's id (empty if the kernel does not say).
std::string current_boot_id();
// Writes atomically (path.tmp, then rename). Empty string on success, else why not.
std::string write_resume_state(const std::string& path, const ResumeState& s);
// Reads and judges the file: older than max_age_s (by written_ns against now_ns), written in
// the future by more than a second, on another boot, or with an origin that is not finite or
// outside ±10 km: ignored.
ResumeRead read_resume_state(const std::string& path, int64_t now_ns, double max_age_s, const std::string& boot_id);
// Removes the file (the vehicle is on the ground). Empty string on success or if there was none.
std::string remove_resume_state(const std::string& path);

// The service thread's side: keeps the file while the vehicle is armed (written on arming, when
// the mode or arming point changes, and every heartbeat_s, so that its age says how long ago a
// flightd last flew the vehicle) and removes it once the vehicle is disarmed. A failure is
// returned once, when it begins, so that a full /run does not fill the log too.
class ResumeStateKeeper {
 public:
  ResumeStateKeeper(std::string path, std::string boot_id, double heartbeat_s = 0.5)
      : path_(std::move(path)), boot_id_(std::move(boot_id)), heartbeat_ns_(static_cast<int64_t>(heartbeat_s * 1e9)) {}
  // Called at least every heartbeat_s with what the loop's snapshot says.
  std::string update(bool armed, const std::array<double, 3>& origin_m, const std::string& mode,
                     const std::string& controller, int64_t now_ns);
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_, boot_id_;
  int64_t heartbeat_ns_;
  bool written_ = false;
  bool failing_ = false;
  int64_t last_write_ns_ = 0;
  ResumeState last_;
};

}  // namespace flight::daemon
