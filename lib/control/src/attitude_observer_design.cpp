#include "flight/control/attitude_observer_design.hpp"

#include <stdexcept>

#include "flight/control/hover_model.hpp"

namespace flight::control {

AttitudeObserverDesign design_attitude_observer(const Eigen::Vector3d& j, const Poles& fb, const Poles& obs,
                                                double period_s) {
  if (fb.size() != 9) throw std::invalid_argument("state feedback needs 9 poles (6 states + 3 integrals)");
  if (obs.size() != 3) throw std::invalid_argument("the observer needs 3 poles");
  for (const auto& p : fb)
    if (!(p.real() < 0.0)) throw std::invalid_argument("feedback poles must be in the left half plane");
  for (const auto& p : obs)
    if (!(p.real() < 0.0)) throw std::invalid_argument("observer poles must be in the left half plane");
  AttitudeObserverDesign d;
  d.plant = attitude_model(j, Eigen::MatrixXd::Identity(3, 3));
  d.extended = with_integral_action(d.plant);
  const PlaceResult pr = place(d.extended.A, d.extended.B, fb);
  if (!pr.error.empty()) throw std::invalid_argument(pr.error);
  d.K = pr.K;
  d.closed_loop_poles = eigenvalues(d.extended.A - d.extended.B * d.K);
  d.observer = reduced_order_observer(d.plant.A, d.plant.B, 3, obs);
  if (!d.observer.error.empty()) throw std::invalid_argument(d.observer.error);
  d.observer_poles = eigenvalues(d.observer.F);
  StateSpace oc;
  oc.A = d.observer.F;
  oc.B = Eigen::MatrixXd(3, 6);
  oc.B << d.observer.Gy, d.observer.Gu;
  oc.C = Eigen::MatrixXd::Identity(3, 3);
  oc.D = Eigen::MatrixXd::Zero(3, 6);
  oc.D.leftCols(3) = d.observer.L;
  d.observer_discrete = c2d_tustin(oc, period_s);
  return d;
}

}  // namespace flight::control
