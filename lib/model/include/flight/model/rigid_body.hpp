#pragma once
// Nonlinear 6-DOF multirotor: Newton-Euler rigid body with quaternion attitude, first-order motor
// dynamics and ground contact. Seed 000 eq. 3 and seed 004 eq. 2-5, kept nonlinear, including the
// gyroscopic term w x (J w) that the linear models drop. The model's enabled effects (effects.hpp)
// are applied on top: this is the truth plant of the simulator.
#include <array>
#include <random>
#include <vector>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include "flight/model/vehicle_model.hpp"

namespace flight::model {

struct PlantState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();     // world ENU
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();   // world
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d omega_radps = Eigen::Vector3d::Zero();    // body
  std::array<double, kMaxRotors> rotor_radps{};             // actual rotor speeds
};

struct PlantDerivative {
  Eigen::Vector3d dposition, dvelocity, domega;
  Eigen::Vector4d dattitude;  // quaternion coefficients (w, x, y, z)
  std::array<double, kMaxRotors> drotor{};
};

class RigidBodyPlant {
 public:
  explicit RigidBodyPlant(const VehicleModel& m);

  // Advances by dt with the rotor speed commands held constant (RK4, then ground contact).
  void step(double dt, const std::array<double, kMaxRotors>& command_radps);
  [[nodiscard]] PlantDerivative derivative(const PlantState& s,
                                           const std::array<double, kMaxRotors>& command_radps) const;
  // Body wrench [T, tau] produced by the given rotor speeds by the nominal model.
  [[nodiscard]] Eigen::Vector4d wrench(const std::array<double, kMaxRotors>& rotor_radps) const;
  // The same with thrust_scale and ground_effect applied at height z.
  [[nodiscard]] Eigen::Vector4d effective_wrench(const std::array<double, kMaxRotors>& rotor_radps, double z_m) const;
  // Simulated time since construction, s (the clock of transport_delay).
  [[nodiscard]] double time() const { return t_; }
  // Specific force in the body frame (what an ideal accelerometer reads).
  [[nodiscard]] Eigen::Vector3d specific_force() const;

  PlantState& state() { return s_; }
  [[nodiscard]] const PlantState& state() const { return s_; }
  [[nodiscard]] bool landed() const { return landed_; }
  [[nodiscard]] bool crashed() const { return crashed_; }
  [[nodiscard]] const Eigen::Vector3d& acceleration() const { return accel_world_; }
  [[nodiscard]] const VehicleModel& model() const { return m_; }
  // Charge drawn from the battery so far, Ah (battery_sag; 0 when it is off).
  [[nodiscard]] double charge_drawn_ah() const { return charge_ah_; }
  // The gust part of the wind now, world frame, m/s.
  [[nodiscard]] const Eigen::Vector3d& gust() const { return gust_; }

  // Touch-down faster than this, or a tilt beyond crash_tilt_rad on the ground, is a crash.
  double crash_speed_mps = 2.0;
  double crash_tilt_rad = 1.2;

 private:
  void apply_ground_contact();
  void update_gust(double dt);
  // The command the rotors see now: the newest one sent at least transport_delay ago.
  std::array<double, kMaxRotors> delayed(const std::array<double, kMaxRotors>& cmd);

  VehicleModel m_;
  Eigen::Matrix<double, 4, Eigen::Dynamic> alloc_;
  PlantState s_;
  Eigen::Vector3d accel_world_ = Eigen::Vector3d::Zero();
  bool landed_ = true;
  bool crashed_ = false;
  double t_ = 0.0;
  double mass_true_;
  // Commands in flight on a delayed command path: (time sent, command), oldest first. A ring
  // would avoid the vector's erase; the queue holds delay / dt entries, a few tens.
  std::vector<std::pair<double, std::array<double, kMaxRotors>>> pending_;
  std::array<double, kMaxRotors> applied_{};
  std::array<double, kMaxRotors> spin_{};  // sign of each rotor's drag torque on the body
  double charge_ah_ = 0.0;
  Eigen::Vector3d gust_ = Eigen::Vector3d::Zero();
  std::mt19937_64 gust_rng_;
  std::normal_distribution<double> gust_noise_{0.0, 1.0};
};

}  // namespace flight::model
