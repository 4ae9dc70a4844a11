#include "resume_state.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <yaml-cpp/yaml.h>

namespace flight::daemon {

namespace {

constexpr double kMaxOriginM = 10'000.0;

std::string errno_text(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + std::strerror(errno);
}

}  // namespace

std::string current_boot_id() {
  std::ifstream f("/proc/sys/kernel/random/boot_id");
  std::string id;
  std::getline(f, id);
  return id;
}

std::string write_resume_state(const std::string& path, const ResumeState& s) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "origin_m" << YAML::Value << YAML::Flow << YAML::BeginSeq << s.origin_m[0] << s.origin_m[1]
      << s.origin_m[2] << YAML::EndSeq;
  out << YAML::Key << "written_ns" << YAML::Value << s.written_ns;
  out << YAML::Key << "boot_id" << YAML::Value << s.boot_id;
  out << YAML::Key << "mode" << YAML::Value << s.mode;
  out << YAML::Key << "controller" << YAML::Value << s.controller;
  out << YAML::EndMap;
  const std::string text = std::string(out.c_str()) + "\n";

  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return errno_text("cannot write", tmp);
  const ssize_t n = ::write(fd, text.data(), text.size());
  const bool complete = n == static_cast<ssize_t>(text.size());
  const int write_errno = errno;
  ::close(fd);
  if (!complete) {
    ::unlink(tmp.c_str());
    errno = n < 0 ? write_errno : ENOSPC;
    return errno_text("cannot write", tmp);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string e = errno_text("cannot rename " + tmp + " to", path);
    ::unlink(tmp.c_str());
    return e;
  }
  return {};
}

ResumeRead read_resume_state(const std::string& path, int64_t now_ns, double max_age_s, const std::string& boot_id) {
  ResumeRead r;
  if (::access(path.c_str(), F_OK) != 0 && errno == ENOENT) return r;
  std::ifstream f(path);
  if (!f) {
    r.outcome = ResumeRead::Outcome::ignored;
    r.why = errno_text("cannot read", path);
    return r;
  }
  std::stringstream text;
  text << f.rdbuf();
  r.outcome = ResumeRead::Outcome::ignored;
  try {
    const YAML::Node n = YAML::Load(text.str());
    const YAML::Node o = n["origin_m"];
    if (!n.IsMap() || !o || !o.IsSequence() || o.size() != 3 || !n["written_ns"]) {
      r.why = path + ": not a resume state (origin_m [x, y, z] and written_ns are required)";
      return r;
    }
    for (size_t i = 0; i < 3; ++i) r.state.origin_m[i] = o[i].as<double>();
    r.state.written_ns = n["written_ns"].as<int64_t>();
    if (n["boot_id"]) r.state.boot_id = n["boot_id"].as<std::string>();
    if (n["mode"]) r.state.mode = n["mode"].as<std::string>();
    if (n["controller"]) r.state.controller = n["controller"].as<std::string>();
  } catch (const YAML::Exception& e) {
    r.why = path + ": not a resume state: " + e.what();
    return r;
  }
  for (double v : r.state.origin_m) {
    if (!std::isfinite(v) || std::abs(v) > kMaxOriginM) {
      r.why = path + ": arming point not finite or beyond 10 km";
      return r;
    }
  }
  if (!boot_id.empty() && r.state.boot_id != boot_id) {
    r.why = path + ": written before this boot";
    return r;
  }
  const double age_s = static_cast<double>(now_ns - r.state.written_ns) * 1e-9;
  if (age_s < -1.0) {
    r.why = path + ": written " + std::to_string(-age_s) + " s in the future";
    return r;
  }
  if (age_s > max_age_s) {
    char buf[160];
    std::snprintf(buf, sizeof buf, ": %.1f s old, more than the %.1f s a resume may be (resume.max_age_s)", age_s,
                  max_age_s);
    r.why = path + buf;
    return r;
  }
  r.outcome = ResumeRead::Outcome::resume;
  return r;
}

std::string remove_resume_state(const std::string& path) {
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) return errno_text("cannot remove", path);
  return {};
}

std::string ResumeStateKeeper::update(bool armed, const std::array<double, 3>& origin_m, const std::string& mode,
                                      const std::string& controller, int64_t now_ns) {
  std::string err;
  if (!armed) {
    if (!written_) return {};
    err = remove_resume_state(path_);
    written_ = err.empty() ? false : written_;
  } else if (!written_ || origin_m != last_.origin_m || mode != last_.mode || controller != last_.controller ||
             now_ns - last_write_ns_ >= heartbeat_ns_) {
    last_ = {origin_m, now_ns, boot_id_, mode, controller};
    err = write_resume_state(path_, last_);
    if (err.empty()) {
      written_ = true;
      last_write_ns_ = now_ns;
    }
  }
  const bool was_failing = failing_;
  failing_ = !err.empty();
  return failing_ && !was_failing ? err : std::string();
}

}  // namespace flight::daemon
