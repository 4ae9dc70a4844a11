#pragma once
// Seeds 001 and 004's numbers next to ours, for `flight-design papers`: seed 001's hover speed,
// placed poles and observer poles, and the delay the attitude loop tolerates (which the paper
// does not print: it flies with a measured 30 ms mean network delay, so the margin is what says
// whether that was safe); seed 004's link range and its packet-loss threshold.
#include <vector>

#include "flight/control/attitude_observer_design.hpp"
#include "papers_seed002.hpp"

namespace flight::design {

// The smallest input delay (the same on the three torque channels) that destabilises seed 001's
// continuous attitude loop: plant, state feedback with integral action, reduced-order observer
// fed the undelayed torques (as the plugin does). Found by bisection on a Pade model of the delay.
double seed001_continuous_delay_margin_s(const control::AttitudeObserverDesign& d);

// The discrete loop at period T (ZOH plant, Tustin integrators and observer) with `extra`
// whole periods of delay between the computed and the applied torques: its spectral radius.
double seed001_discrete_spectral_radius(const control::AttitudeObserverDesign& d, double period_s, int extra);

// Seed 004's discrete LQR (12-state hover model, ZOH at period_s, Bryson weights of the lqr
// plugin's defaults) with Bernoulli loss of each sample's command (equivalently of the state it
// is computed from) and hold-last-value: the loss probability at which the loop stops being
// mean-square stable (control/mjls.hpp). NaN if the model file cannot be read.
double seed004_loss_threshold(const std::string& model_file, double period_s);

std::vector<PaperRow> seed001_rows(const std::string& model_file);
std::vector<PaperRow> seed004_rows(const std::string& model_file);

}  // namespace flight::design
