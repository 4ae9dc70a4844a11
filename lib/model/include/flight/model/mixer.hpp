#pragma once
// Turns a wrench request (collective thrust, body torques) into rotor speeds through the
// pseudo-inverse of the allocation matrix, clamped to the rotors' speed range. Computed once from
// the model; mix() does not allocate and is safe to call from the RT loop.
#include <Eigen/Core>
#include "flight/model/vehicle_model.hpp"

namespace flight::model {

class Mixer {
 public:
  explicit Mixer(const VehicleModel& m);
  // wrench = [T, tau_x, tau_y, tau_z]; writes rotor_count speeds (rad/s) into out.
  // Returns true when no rotor had to be clamped.
  bool mix(const Eigen::Vector4d& wrench, double* out_radps) const;
  [[nodiscard]] int rotor_count() const { return n_; }

 private:
  int n_;
  double w_min_sq_, w_max_sq_;
  double w_min_, w_max_;
  Eigen::Matrix<double, kMaxRotors, 4> inverse_;  // rows beyond n_ unused
};

}  // namespace flight::model
