#include "lpf_pid_hinf.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/numeric_diff_first_order_function.h>

namespace flight::design {

using control::TransferFunction;

namespace {

TransferFunction k_of(const LpfPidParams& p) { return control::lpf_pid_tf(p.kp, p.ki, p.kd, p.n_s); }

LpfPidParams from_log(const double* x) {
  return {std::exp(x[0]), std::exp(x[1]), std::exp(x[2]), std::exp(x[3]), std::exp(x[4])};
}

// log of the smoothed norm: (1/p) log sum n_i^p over the grid, computed from the largest term.
struct SmoothedGamma {
  const TransferFunction* g;
  const Weights* w;
  std::vector<double> grid;
  double p = 30.0;

  bool operator()(const double* x, double* cost) const {
    const LpfPidParams q = from_log(x);
    if (!closed_loop_stable(*g, q)) return false;
    const TransferFunction k = k_of(q), f = control::lowpass_tf(q.tf_s);
    std::vector<double> logs;
    logs.reserve(grid.size());
    for (double wr : grid) {
      const std::complex<double> s(0.0, wr);
      const std::complex<double> gk = control::evaluate(*g, s) * control::evaluate(k, s);
      const std::complex<double> sens = 1.0 / (1.0 + gk * control::evaluate(f, s));
      const double n2 = std::norm(control::evaluate(w->w1, s) * sens) +
                        std::norm(control::evaluate(w->w2, s) * control::evaluate(k, s) * sens) +
                        std::norm(control::evaluate(w->w3, s) * gk * sens);
      logs.push_back(0.5 * std::log(n2));
    }
    const double m = *std::max_element(logs.begin(), logs.end());
    double sum = 0.0;
    for (double l : logs) sum += std::exp(p * (l - m));
    *cost = m + std::log(sum) / p;
    return std::isfinite(*cost);
  }
};

}  // namespace

bool closed_loop_stable(const TransferFunction& g, const LpfPidParams& p) {
  const control::StateSpace c = control::closed_loop(g, k_of(p), control::lowpass_tf(p.tf_s));
  const Eigen::VectorXcd ev = control::eigenvalues(c.A);
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (!(ev[i].real() < 0.0)) return false;
  return true;
}

double mixed_sensitivity_gamma(const TransferFunction& g, const LpfPidParams& p, const Weights& w) {
  return control::mixed_sensitivity_norm(g, k_of(p), control::lowpass_tf(p.tf_s), w.w1, w.w2, w.w3, 1e-5, 1e5, 20001);
}

HinfTuning tune_lpf_pid_hinf(const TransferFunction& g, const Weights& w, const LpfPidParams& start, int max_iterations) {
  HinfTuning r;
  r.params = start;
  r.gamma_start = mixed_sensitivity_gamma(g, start, w);
  r.stable = closed_loop_stable(g, start);
  if (!r.stable || start.kp <= 0.0 || start.ki <= 0.0 || start.kd <= 0.0 || start.n_s <= 0.0 || start.tf_s <= 0.0) {
    r.message = "the start must be a stable loop with all five parameters positive";
    r.gamma = r.gamma_start;
    return r;
  }
  auto* functor = new SmoothedGamma{&g, &w, {}, 30.0};
  for (int i = 0; i <= 1200; ++i) functor->grid.push_back(1e-5 * std::pow(1e10, i / 1200.0));
  double x[5] = {std::log(start.kp), std::log(start.ki), std::log(start.kd), std::log(start.n_s), std::log(start.tf_s)};
  ceres::GradientProblem problem(new ceres::NumericDiffFirstOrderFunction<SmoothedGamma, ceres::CENTRAL, 5>(functor));
  ceres::GradientProblemSolver::Options options;
  options.max_num_iterations = max_iterations;
  options.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, x, &summary);
  r.params = from_log(x);
  r.stable = closed_loop_stable(g, r.params);
  r.gamma = mixed_sensitivity_gamma(g, r.params, w);
  r.message = summary.BriefReport();
  return r;
}

}  // namespace flight::design
