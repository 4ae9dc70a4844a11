#include "sim_plant.hpp"

#include <cmath>

#include <fmt/format.h>

namespace flight::sim {

namespace {

class Multirotor final : public SimPlant {
 public:
  Multirotor(const model::VehicleModel& m, const Eigen::Vector3d& start) : plant_(m) {
    plant_.state().position_m = start;
  }
  int actuator_count() const override { return plant_.model().rotor_count; }
  Sensed fill(msg::PlantTruth& truth, msg::MotorFeedback& fb) const override {
    const auto& s = plant_.state();
    truth.landed(plant_.landed());
    truth.crashed(plant_.crashed());
    for (int i = 0; i < 3; ++i) {
      truth.position_m()[i] = s.position_m[i];
      truth.velocity_mps()[i] = s.velocity_mps[i];
      truth.angular_velocity_radps()[i] = s.omega_radps[i];
      truth.acceleration_mps2()[i] = plant_.acceleration()[i];
    }
    truth.attitude_q({s.attitude.w(), s.attitude.x(), s.attitude.y(), s.attitude.z()});
    truth.rotor_count(static_cast<uint32_t>(plant_.model().rotor_count));
    fb.count(static_cast<uint32_t>(plant_.model().rotor_count));
    for (int i = 0; i < model::kMaxRotors; ++i) {
      truth.rotor_speed_radps()[i] = s.rotor_radps[i];
      fb.rotor_speed_radps()[i] = s.rotor_radps[i];
    }
    return {s.omega_radps, plant_.specific_force()};
  }
  void step(double h, const Actuators& command) override { plant_.step(h, command); }
  bool crashed() const override { return plant_.crashed(); }
  std::string where() const override {
    const auto& p = plant_.state().position_m;
    return fmt::format("position ({:.2f}, {:.2f}, {:.2f})", p.x(), p.y(), p.z());
  }
  std::string describe() const override {
    return fmt::format("vehicle '{}', hover {:.1f} rad/s", plant_.model().name, plant_.model().hover_rotor_speed());
  }

 private:
  model::RigidBodyPlant plant_;
};

class Heli2Dof final : public SimPlant {
 public:
  Heli2Dof(const model::Heli2DofModel& m, const Eigen::Vector3d& pivot, const mission::AttitudeSteps* d)
      : plant_(m), pivot_(pivot), disturbance_(d) {}
  int actuator_count() const override { return 2; }
  Sensed fill(msg::PlantTruth& truth, msg::MotorFeedback& fb) const override {
    const auto& x = plant_.state();
    const Eigen::Quaterniond q = heli2dof_attitude(x[0], x[1]);
    const Eigen::Vector3d w = heli2dof_body_rates(x[0], x[2], x[3]);
    // The body turns about a fixed pivot: never landed, and a crash is not a thing it can do.
    truth.landed(false);
    truth.crashed(false);
    for (int i = 0; i < 3; ++i) {
      truth.position_m()[i] = pivot_[i];
      truth.velocity_mps()[i] = 0.0;
      truth.angular_velocity_radps()[i] = w[i];
      truth.acceleration_mps2()[i] = 0.0;
    }
    truth.attitude_q({q.w(), q.x(), q.y(), q.z()});
    truth.rotor_count(2);
    fb.count(2);
    for (int i = 0; i < 2; ++i) fb.voltage_v()[i] = plant_.applied()[i];
    // An IMU at the pivot reads gravity only (the centripetal terms of a body-mounted IMU are
    // left out: the estimator takes the attitude from the pose).
    return {w, q.conjugate() * Eigen::Vector3d(0.0, 0.0, plant_.model().gravity_mps2)};
  }
  void step(double h, const Actuators& command) override {
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    if (disturbance_) {
      const auto t = disturbance_->disturbance(plant_.time());
      d = Eigen::Vector2d(t[0], t[1]);
    }
    plant_.step(h, model::Heli2DofInput(command[0], command[1]), d);
  }
  bool crashed() const override { return false; }
  std::string where() const override {
    return fmt::format("pitch {:.3f} rad, yaw {:.3f} rad", plant_.state()[0], plant_.state()[1]);
  }
  std::string describe() const override {
    const auto trim = model::heli2dof_trim(plant_.model(), 0.0);
    return fmt::format("2-DOF helicopter '{}', pitch-zero trim Vp {:.2f} V, Vy {:.2f} V", plant_.model().name,
                       trim[0], trim[1]);
  }

 private:
  model::Heli2DofPlant plant_;
  Eigen::Vector3d pivot_;
  const mission::AttitudeSteps* disturbance_;
};

}  // namespace

Eigen::Quaterniond heli2dof_attitude(double pitch, double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()));
}

Eigen::Vector3d heli2dof_body_rates(double pitch, double pitch_rate, double yaw_rate) {
  // ZYX rates to body rates with roll 0 and FLU pitch theta = -pitch:
  // p = -sin(theta) yaw', q = theta', r = cos(theta) yaw'.
  const double th = -pitch;
  return {-std::sin(th) * yaw_rate, -pitch_rate, std::cos(th) * yaw_rate};
}

std::unique_ptr<SimPlant> make_multirotor(const model::VehicleModel& m, const Eigen::Vector3d& start) {
  return std::make_unique<Multirotor>(m, start);
}

std::unique_ptr<SimPlant> make_heli2dof(const model::Heli2DofModel& m, const Eigen::Vector3d& pivot,
                                        const mission::AttitudeSteps* disturbance) {
  return std::make_unique<Heli2Dof>(m, pivot, disturbance);
}

}  // namespace flight::sim
