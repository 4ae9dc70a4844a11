#pragma once
// Replays a model against a recording: equation error for the forces and torques, simulation error
// for the rotor speeds. The replay works on the intervals [t_k, t_k+1] between samples, where the
// command is held: the measured force is m times the specific force, the accelerometer's (the mean
// of its two ends, less its bias) when the recording has one, else R^T (dv/dt + g e_z) with
// dv/dt = (v_k+1 - v_k) / dt and R at the interval's midpoint; the measured torque is
// J dw/dt + w x J w (Euler), with w from the gyro (less its bias) when recorded, else from the
// state; the modelled ones come from the mean squared rotor speed over the interval. Rotor speeds, when recorded, drive the
// modelled wrench directly; otherwise the commands are run through the model's motor dynamics (lag,
// delay) first, so that those effects show in the forces.
#include <string>
#include <vector>

#include "flight/model/vehicle_model.hpp"
#include "flight_log.hpp"
#include "imu_channels.hpp"

namespace flight::modelfit {

// Residual channels: body force x, y, z (N), body torque x, y, z (N m), then one per rotor (rad/s)
// when speeds were recorded.
inline constexpr int kForceChannels = 3, kTorqueChannels = 3, kWrenchChannels = 6;
// Intervals lower than this are left out: the vehicle is leaving or touching the ground, where
// contact forces act that no effect in the catalogue models.
inline constexpr double kContactHeight_m = 0.01;

// Where the measured force and torque came from, with what was taken out of the IMU's readings.
struct ChannelSources {
  std::string force = "velocity_difference";  // or "accelerometer"
  std::string torque = "rate_difference";     // or "gyro"
  ImuBias accel_bias;                          // m/s^2, body frame (when the accelerometer is used)
  ImuBias gyro_bias;                           // rad/s, body frame (when the gyro is used)
};

struct Replay {
  const FlightLog* log = nullptr;
  model::VehicleModel nominal;
  int channels = 0;
  std::vector<std::string> names;
  size_t n = 0;                            // intervals: log size - 1
  std::vector<double> dt, t_mid, z_mid;
  std::vector<Eigen::Vector3d> v_body;     // body velocity at the midpoint
  std::vector<Eigen::Quaterniond> q_mid;   // attitude at the midpoint (body -> world)
  std::vector<Eigen::Vector3d> omega_mid;  // body rates at the midpoint
  std::vector<Eigen::Matrix<double, 6, 1>> wrench_measured;
  std::vector<uint8_t> valid;              // both ends airborne, above kContactHeight_m, finite
  ChannelSources sources;
  // Per channel, the lag of the differences its noise floor is taken from. Neighbouring intervals
  // share a sample, so their noise is correlated and neighbouring differences misjudge it: the mean
  // of an accelerometer's two ends by sqrt 2 too low, a difference of gyro rates by sqrt 1.5 too
  // high; differences two apart are right for both. The channels from the state's differences
  // keep lag 1, the floor every verdict so far was drawn with.
  std::vector<int> noise_lag;
  double mean_dt = 0.0;
  // Every channel's measured value, c * n + k (the fit reads it on every evaluation).
  std::vector<double> measured_all;
  // Rotor speeds of the nominal motor model driven by the commands: what simulate_rotors returns
  // for any set of effects that leaves the motor model alone (most of the catalogue), computed once.
  std::vector<Rotors> sim_nominal;

  // Measured value of channel c over interval k (rotor channels: speed at t_k+1).
  [[nodiscard]] double measured(int c, size_t k) const;
};

// Prepares the measured side. Returns an empty string on success.
std::string make_replay(const FlightLog& log, const model::VehicleModel& nominal, Replay& out);

// The model's prediction of every channel, [c][k] laid out as c * n + k.
void predict(const Replay& r, const model::ModelEffects& effects, std::vector<double>& out);

// Residual measured - predicted, same layout.
void residual(const Replay& r, const model::ModelEffects& effects, std::vector<double>& out);

// Whether the effects change the rotor speeds the commands produce (lag, delay, gains).
bool changes_rotor_speeds(const model::ModelEffects& e);

// Rotor speeds the model's motor dynamics produce from the recorded commands, at every sample
// (exact solution of the first-order response to a held, delayed command).
void simulate_rotors(const FlightLog& log, const model::VehicleModel& nominal, const model::ModelEffects& e,
                     std::vector<Rotors>& out);

}  // namespace flight::modelfit
