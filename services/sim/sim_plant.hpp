#pragma once
// The plants flight-sim can run, behind what its loop needs: the state as truth, gyro, specific
// force and actuator feedback, and a step with the actuator commands held. The multirotor takes
// rotor speeds; the 2-DOF helicopter takes motor voltages in the same command array (its first
// two entries, Vp and Vy), the meaning a FLIGHT_OUTPUT_MOTOR_VOLTAGE controller gives it.
#include <array>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "flight/mission/attitude_steps.hpp"
#include "flight/model/heli2dof.hpp"
#include "flight/model/rigid_body.hpp"
#include "flight/msg/MotorFeedback.h"
#include "flight/msg/PlantTruth.h"

namespace flight::sim {

using Actuators = std::array<double, model::kMaxRotors>;

struct Sensed {
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();       // body FLU, noise-free
  Eigen::Vector3d specific_force = Eigen::Vector3d::Zero();   // body FLU, noise-free
};

class SimPlant {
 public:
  virtual ~SimPlant() = default;
  [[nodiscard]] virtual int actuator_count() const = 0;
  // Truth and feedback (stamps and sequence numbers are the caller's) and the ideal IMU.
  virtual Sensed fill(msg::PlantTruth& truth, msg::MotorFeedback& fb) const = 0;
  virtual void step(double h, const Actuators& command) = 0;
  [[nodiscard]] virtual bool crashed() const = 0;
  [[nodiscard]] virtual std::string where() const = 0;  // for the crash message
  [[nodiscard]] virtual std::string describe() const = 0;
};

std::unique_ptr<SimPlant> make_multirotor(const model::VehicleModel& m, const Eigen::Vector3d& start);
// `disturbance` (optional): torque pulses from a reference file, applied to the physics.
std::unique_ptr<SimPlant> make_heli2dof(const model::Heli2DofModel& m, const Eigen::Vector3d& pivot,
                                        const mission::AttitudeSteps* disturbance);

// Attitude of the helicopter's body: yaw about world z, then its pitch (nose up) about the body's
// y axis, which in FLU is a negative rotation; and the body rates that go with the angle rates.
Eigen::Quaterniond heli2dof_attitude(double pitch, double yaw);
Eigen::Vector3d heli2dof_body_rates(double pitch, double pitch_rate, double yaw_rate);

}  // namespace flight::sim
