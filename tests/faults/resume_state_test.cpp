// The state a flightd leaves while armed, for the one started after it dies
// (daemon/resume_state.hpp): what is trusted, what is not, and when the file exists.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "fault_util.hpp"
#include "resume_state.hpp"

namespace fd = flight::daemon;
using flight::faults::contains;
using flight::faults::read_file;
using flight::faults::TempDir;
using flight::faults::write_file;
using Outcome = fd::ResumeRead::Outcome;

namespace {

constexpr int64_t kSecond = 1'000'000'000;
const std::string kBoot = "3f1c0a52-6a0e-4d0b-9a55-0d7e2c1b4e11";

fd::ResumeState state_at(int64_t written_ns) {
  fd::ResumeState s;
  s.origin_m = {0.25, -1.5, 0.125};
  s.written_ns = written_ns;
  s.boot_id = kBoot;
  s.mode = "mission";
  s.controller = "pid cascade: it's \"quoted\"\nand two lines";
  return s;
}

}  // namespace

TEST(ResumeState, WhatIsWrittenIsReadBackExactly) {
  TempDir dir;
  const std::string path = dir.file("resume");
  ASSERT_EQ(fd::write_resume_state(path, state_at(100 * kSecond)), "");
  const auto r = fd::read_resume_state(path, 101 * kSecond, 10.0, kBoot);
  ASSERT_EQ(r.outcome, Outcome::resume) << r.why;
  EXPECT_EQ(r.state.origin_m, state_at(0).origin_m);
  EXPECT_EQ(r.state.written_ns, 100 * kSecond);
  EXPECT_EQ(r.state.mode, "mission");
  EXPECT_EQ(r.state.controller, state_at(0).controller);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(ResumeState, NoFileIsNoResumeAndNoComplaint) {
  TempDir dir;
  const auto r = fd::read_resume_state(dir.file("absent"), kSecond, 10.0, kBoot);
  EXPECT_EQ(r.outcome, Outcome::none);
  EXPECT_EQ(r.why, "");
}

TEST(ResumeState, AFileTooOldFromTheFutureOrFromAnotherBootIsIgnoredWithTheReason) {
  TempDir dir;
  const std::string path = dir.file("resume");
  ASSERT_EQ(fd::write_resume_state(path, state_at(100 * kSecond)), "");
  auto r = fd::read_resume_state(path, 111 * kSecond, 10.0, kBoot);
  EXPECT_EQ(r.outcome, Outcome::ignored);
  EXPECT_TRUE(contains(r.why, "11.0 s old"));
  r = fd::read_resume_state(path, 98 * kSecond, 10.0, kBoot);
  EXPECT_EQ(r.outcome, Outcome::ignored);
  EXPECT_TRUE(contains(r.why, "in the future"));
  r = fd::read_resume_state(path, 101 * kSecond, 10.0, "another-boot");
  EXPECT_EQ(r.outcome, Outcome::ignored);
  EXPECT_TRUE(contains(r.why, "before this boot"));
}

TEST(ResumeState, AMalformedOrNonFiniteFileIsIgnoredNotTrusted) {
  TempDir dir;
  const std::string path = dir.file("resume");
  const std::string stamp = "written_ns: " + std::to_string(100 * kSecond) + "\nboot_id: " + kBoot + "\n";
  for (const std::string& text : {std::string("origin_m: [0, 0]\n") + stamp, std::string("origin_m: [0, .nan, 0]\n") + stamp,
                                  std::string("origin_m: [0, 0, 1e300]\n") + stamp, std::string("origin_m: [0, 0, zero]\n") + stamp,
                                  std::string("origin_m: [0, 0, 0]\n"), std::string("{{{ not yaml"), std::string("")}) {
    write_file(path, text);
    const auto r = fd::read_resume_state(path, 101 * kSecond, 10.0, kBoot);
    EXPECT_EQ(r.outcome, Outcome::ignored) << text;
    EXPECT_TRUE(contains(r.why, path)) << text;
  }
}

TEST(ResumeState, AnUnwritableDirectoryIsAnErrorThatNamesThePath) {
  const auto e = fd::write_resume_state("/nonexistent-dir/resume", state_at(kSecond));
  EXPECT_TRUE(contains(e, "/nonexistent-dir/resume.tmp"));
}

TEST(ResumeStateKeeper, TheFileExistsExactlyWhileArmedAndStaysFresh) {
  TempDir dir;
  const std::string path = dir.file("resume");
  fd::ResumeStateKeeper keeper(path, kBoot, 0.5);
  const std::array<double, 3> origin{1.0, 2.0, 0.0};
  EXPECT_EQ(keeper.update(false, origin, "disarmed", "pid_cascade", 1 * kSecond), "");
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_EQ(keeper.update(true, origin, "mission", "pid_cascade", 2 * kSecond), "");
  ASSERT_TRUE(std::filesystem::exists(path));
  // Armed for a while: the file is rewritten every heartbeat, so a reader 10 s later knows
  // whether the writer died long ago or just now.
  for (int64_t t = 2 * kSecond; t <= 20 * kSecond; t += kSecond / 10)
    ASSERT_EQ(keeper.update(true, origin, "mission", "pid_cascade", t), "");
  auto r = fd::read_resume_state(path, 20 * kSecond + kSecond / 10, 1.0, kBoot);
  ASSERT_EQ(r.outcome, Outcome::resume) << r.why;
  EXPECT_EQ(r.state.origin_m, origin);
  // A mode change is written at once.
  ASSERT_EQ(keeper.update(true, origin, "fallback", "pid_cascade", 20 * kSecond + kSecond / 5), "");
  EXPECT_TRUE(contains(read_file(path), "fallback"));
  ASSERT_EQ(keeper.update(false, origin, "disarmed", "pid_cascade", 21 * kSecond), "");
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(ResumeStateKeeper, AWriteFailureIsReportedOnceNotEveryHeartbeat) {
  fd::ResumeStateKeeper keeper("/nonexistent-dir/resume", kBoot, 0.5);
  const std::array<double, 3> origin{};
  EXPECT_TRUE(contains(keeper.update(true, origin, "mission", "x", kSecond), "/nonexistent-dir"));
  for (int i = 2; i < 10; ++i) EXPECT_EQ(keeper.update(true, origin, "mission", "x", i * kSecond), "");
}
