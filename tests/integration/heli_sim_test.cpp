// flight-sim --plant heli2dof in lockstep, driven over Fast DDS by this test as flightd would be:
// each step's PlantTruth is answered with motor voltages. The trim voltages hold the body level;
// one volt more on the pitch motor lifts the nose (and, through K_y1, turns it), which the truth's
// attitude and the gyro show with the signs of the FLU frame.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "child_process.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/topics.hpp"
#include "flight/dds/wait.hpp"
#include "flight/model/heli2dof.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "test_domain.hpp"

namespace fm = flight::msg;
using flight::dds::QosKind;

namespace {

struct Seen {
  std::mutex mu;
  std::condition_variable cv;
  std::vector<fm::PlantTruth> truth;
  std::vector<fm::ImuSample> imu;
};

TEST(HeliSim, LockstepTrimHoldsAndPitchVoltsLiftTheNose) {
  const int domain = flight::test::leased_domain(150, 219);
  const auto dir = std::filesystem::temp_directory_path() / ("flight-heli-sim-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const pid_t sim = flight::test::spawn(
      {FLIGHT_SIM, "--plant", "heli2dof", "--model", FLIGHT_SOURCE_DIR "/deploy/models/heli2dof.yaml", "--lockstep",
       "--domain", std::to_string(domain), "--gyro-noise", "0", "--accel-noise", "0"},
      (dir / "sim.txt").string());
  ASSERT_GT(pid_t{sim}, 0);

  std::string err;
  auto p = flight::dds::Participant::create(domain, "heli-sim-test", err);
  ASSERT_TRUE(p) << err;
  Seen seen;
  auto truth_r = p->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(
      flight::dds::topic::plant_truth, QosKind::lockstep,
      [&](const fm::PlantTruth& t) {
        std::lock_guard<std::mutex> l(seen.mu);
        if (seen.truth.empty() || t.step() > seen.truth.back().step()) seen.truth.push_back(t);
        seen.cv.notify_all();
      },
      err);
  auto imu_r = p->reader<fm::ImuSample, fm::ImuSamplePubSubType>(
      flight::dds::topic::imu_sample, QosKind::lockstep,
      [&](const fm::ImuSample& s) {
        std::lock_guard<std::mutex> l(seen.mu);
        if (seen.imu.empty() || s.step() > seen.imu.back().step()) seen.imu.push_back(s);
      },
      err);
  auto cmd_w = p->writer<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(flight::dds::topic::actuator_command,
                                                                           QosKind::lockstep, err);
  ASSERT_TRUE(truth_r && imu_r && cmd_w) << err;

  const flight::model::Heli2DofModel model;
  const auto trim = flight::model::heli2dof_trim(model, 0.0);
  constexpr uint64_t kHold = 500, kSteps = 900;  // 1 s at trim, then 0.8 s with +1 V on the pitch motor
  bool timed_out = false;
  for (uint64_t k = 0; k < kSteps && !timed_out; ++k) {
    {
      std::unique_lock<std::mutex> l(seen.mu);
      timed_out = !seen.cv.wait_for(l, std::chrono::seconds(30),
                                    [&] { return !seen.truth.empty() && seen.truth.back().step() >= k; });
    }
    fm::ActuatorCommand c;
    c.step(k);
    c.armed(true);
    c.count(2);
    c.rotor_speed_radps()[0] = trim[0] + (k >= kHold ? 1.0 : 0.0);
    c.rotor_speed_radps()[1] = trim[1];
    cmd_w->write(c);
  }
  kill(sim, SIGTERM);
  int st = 0;
  waitpid(sim, &st, 0);
  ASSERT_FALSE(timed_out) << flight::test::slurp((dir / "sim.txt").string());
  p->close(truth_r);
  p->close(imu_r);

  std::lock_guard<std::mutex> l(seen.mu);
  ASSERT_GE(seen.truth.size(), kSteps);
  auto angles = [&](size_t k) {
    const auto& q = seen.truth[k].attitude_q();
    const Eigen::Quaterniond a(q[0], q[1], q[2], q[3]);
    const Eigen::Vector3d f = a * Eigen::Vector3d::UnitX();  // the nose
    return Eigen::Vector2d(std::asin(f.z()), std::atan2(f.y(), f.x()));  // pitch (nose up), yaw
  };
  EXPECT_NEAR(angles(kHold)[0], 0.0, 1e-9);
  EXPECT_NEAR(angles(kHold)[1], 0.0, 1e-9);
  const Eigen::Vector2d end = angles(kSteps - 1);
  // +1 V: 0.204 N m on pitch, so pitch'' = 2.37 rad/s^2 damped by 9.3/s: about 0.2 rad after 0.8 s.
  EXPECT_GT(end[0], 0.1);
  EXPECT_LT(end[0], model.pitch_limits_rad[1]);
  EXPECT_GT(end[1], 0.01);  // K_y1 turns the body toward +yaw
  // Nose up in FLU is a negative rotation about body y.
  ASSERT_GE(seen.imu.size(), kSteps - 1);
  EXPECT_LT(seen.imu[kSteps - 2].gyro_radps()[1], -0.05);
  EXPECT_NEAR(seen.imu[kHold - 1].accel_mps2()[2], model.gravity_mps2, 1e-9);
}

}  // namespace
