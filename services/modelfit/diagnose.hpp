#pragma once
// The diagnosis: replay the nominal model, locate the mismatch, then name the smallest set of
// catalogue effects that explains it. Forward selection: each round fits every remaining
// candidate added to the set found so far, on the whole recording; the one with the lowest BIC
// (chi-square + k ln n) is then cross-validated over contiguous time blocks, or over the flights
// when the log holds several (fit on the other blocks, score on the held-out one). It joins the
// set only if
//   - BIC falls by more than the penalty of its parameters,
//   - the held-out chi-square falls by more than that penalty in total, and rises by more than the
//     penalty in at most one block (an effect active only at take-off leaves the middle blocks as
//     they were: those count neither way),
//   - on some channel, the mean square of the held-out residual averaged over the detection window
//     (its systematic part) falls by at least min_window_gain: fitting noise can win a little
//     chi-square but cannot do that,
//   - some parameter differs from its nominal value by more than 3 standard errors,
// and it is not a false discovery:
//   - what it changes in some channel (force, torque, rotor speed), averaged over the detection
//     window, clears that window's noise (floor / sqrt(window)) by noise_margin at its 99th
//     percentile: an effect too small to matter is not named however significant it is,
//   - every parameter lies in the range a vehicle of the model's size can have (catalogue's
//     plausible range) and none ends on a bound of the fit,
//   - no channel, on any held-out block or flight, gets worse by more than its noise floor (RMS of
//     the windowed residual).
// Each refused candidate carries the rule that refused it (Candidate::rule).
// When nothing joins, the verdict is "no_missing_physics".
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "catalogue.hpp"
#include "effect_fit.hpp"
#include "mismatch.hpp"
#include "replay.hpp"

namespace flight::modelfit {

struct DiagnoseOptions {
  int folds = 5;
  int max_effects = 3;
  double window_s = 0.1;       // averaging window of the systematic residual
  double threshold = 4.0;      // mismatch: times the averaged noise floor
  double min_window_gain = 0.2;
  double noise_margin = 3.0;   // the effect's windowed change against the windowed noise
  // Candidates cross-validated per round, in BIC order, until one is accepted. With twelve effects
  // several look-alikes of an effect already named can outscore (in BIC) a real one that is
  // weaker: three per round left the rotor drag of slow real flights untested.
  int max_validated = 5;
  std::function<void(const std::string& what, double fraction)> progress;
};

struct NamedEffect {
  std::string name, formula;
  std::map<std::string, double> params, stderr_;
};

struct Candidate {
  int round = 0;
  std::string name;
  double bic_gain = 0.0;       // BIC(without) - BIC(with), whole recording
  double cv_gain = 0.0;        // held-out chi-square saved, summed over blocks
  int blocks_improved = 0;
  int blocks_worse = 0;
  double window_gain = 0.0;    // largest fraction of a channel's held-out windowed mean square removed
  double max_z = 0.0;          // largest |param - nominal| / stderr
  double margin = 0.0;         // largest 99th-percentile windowed change / windowed noise, over channels
  bool accepted = false;
  // Why it was not named, as a stable key (empty when accepted): not_identifiable, needs_another,
  // lower_bic_than_accepted, not_validated, bic, bound, implausible, noise_margin, held_out_chi2,
  // blocks_worse, channel_worse, systematic_residual, significance.
  std::string rule;
  std::string note;
  std::map<std::string, double> params;
};

struct Diagnosis {
  // Blocks of the cross-validation: the flights, when the log holds several (fit on the others,
  // score on each), else time blocks of the one.
  int folds = 0;
  bool folds_are_flights = false;
  std::vector<ChannelMismatch> mismatch;
  std::vector<NamedEffect> effects;
  std::vector<Candidate> candidates;
  std::vector<std::string> channels;
  std::map<std::string, double> rmse_before, rmse_after, noise_floor;
  // Where the force and torque channels came from; with the IMU, its noise per sample as the
  // noise floor counts it (body axes; NaN for a channel not from the IMU).
  ChannelSources sources;
  Eigen::Vector3d accel_noise_mps2 = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d gyro_noise_radps = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // 1 - RMSE after / RMSE before of the held-out windowed residual in noise-floor units: over the
  // mismatch segments (improvement), and over every channel and the whole flight (improvement_whole).
  double improvement = 0.0, improvement_whole = 0.0;
  // With several flights: improvement_whole of each flight, predicted by the fit on the others.
  std::vector<double> improvement_by_flight;
  bool missing_physics = false;
  model::ModelEffects fitted;  // the effects to write into the model file
  // Held-out residual (windowed) before and after, per channel, for the report.
  std::vector<double> t, before, after;
  // For the report's scatter plots, per channel (c * n + k): the recorded value and the held-out
  // prediction with the fitted effects; the regime variables by key; which intervals count.
  std::vector<double> measured, predicted_after;
  std::map<std::string, std::vector<double>> regimes;
  std::vector<uint8_t> valid;
};

// For a process that runs diagnoses: keeps the memory the fit frees in the process instead of
// handing it back to the kernel. Every evaluation allocates and frees buffers of the recording's
// size; returned pages come back zero-filled through page faults, which cost a quarter of the time.
void keep_freed_memory();

std::string diagnose(const FlightLog& log, const model::VehicleModel& nominal, const DiagnoseOptions& opts,
                     Diagnosis& out);

}  // namespace flight::modelfit
