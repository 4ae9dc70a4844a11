#include "tf_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <ceres/ceres.h>

namespace flight::modelfit {

std::vector<double> simulate_fopdt(const std::vector<double>& t, const std::vector<double>& u, double gain,
                                   double tau_s, double delay_s, double offset) {
  const size_t n = t.size();
  std::vector<double> y(n, offset);
  if (n == 0) return y;
  // u delayed by L, as a held signal: on [t_k, t_k+1) it switches at the instants t_j + L that fall
  // inside. Walk those switch times and relax the first-order state exactly across each piece.
  double x = 0.0;  // state without the offset, at rest
  size_t j = 0;    // first input sample whose delayed start t_j + L is after the current time
  double held = 0.0;  // delayed input before the first sample arrives: at rest
  for (size_t k = 0; k + 1 < n; ++k) {
    double now = t[k];
    const double end = t[k + 1];
    while (true) {
      while (j < n && t[j] + delay_s <= now) held = u[j++];
      const double next = j < n ? std::min(end, t[j] + delay_s) : end;
      const double span = next - now;
      if (span > 0) x = gain * held + (x - gain * held) * std::exp(-span / tau_s);
      now = next;
      if (now >= end) break;
    }
    y[k + 1] = offset + x;
  }
  return y;
}

namespace {

struct FopdtCost {
  const std::vector<double>* t;
  const std::vector<double>* u;
  const std::vector<double>* y;
  bool operator()(double const* const* p, double* out) const {
    const auto yh = simulate_fopdt(*t, *u, p[0][0], p[0][1], p[0][2], p[0][3]);
    for (size_t k = 0; k < y->size(); ++k) out[k] = (*y)[k] - yh[k];
    return true;
  }
};

}  // namespace

FopdtFit fit_fopdt(const std::vector<double>& t, const std::vector<double>& u, const std::vector<double>& y) {
  FopdtFit best;
  const size_t n = t.size();
  if (n < 20 || u.size() != n || y.size() != n) {
    best.message = "need at least 20 samples of time, input and output of the same length";
    return best;
  }
  const double span = t.back() - t.front();
  // Starting gain from the ratio of the signals' spreads about their means; dead-time starts over a
  // grid, since the cost has a valley per oscillation period of the input.
  auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); };
  const double mu = mean(u), my = mean(y);
  double su = 0, sy = 0;
  for (size_t k = 0; k < n; ++k) su += (u[k] - mu) * (u[k] - mu), sy += (y[k] - my) * (y[k] - my);
  const double k0 = su > 0 ? std::sqrt(sy / su) : 1.0;
  for (double l0 : {0.0, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0}) {
    for (double tau0 : {0.1, 1.0, 5.0}) {
      if (l0 > 0.25 * span || tau0 > span) continue;
      double p[4] = {k0, tau0, l0, y.front()};
      ceres::Problem problem;
      auto* cost = new ceres::DynamicNumericDiffCostFunction<FopdtCost, ceres::CENTRAL>(new FopdtCost{&t, &u, &y});
      cost->AddParameterBlock(4);
      cost->SetNumResiduals(static_cast<int>(n));
      problem.AddResidualBlock(cost, nullptr, p);
      problem.SetParameterLowerBound(p, 1, 1e-4);
      problem.SetParameterLowerBound(p, 2, 0.0);
      problem.SetParameterUpperBound(p, 2, 0.5 * span);
      ceres::Solver::Options so;
      so.linear_solver_type = ceres::DENSE_QR;
      so.max_num_iterations = 100;
      so.logging_type = ceres::SILENT;
      ceres::Solver::Summary s;
      ceres::Solve(so, &problem, &s);
      const double rmse = std::sqrt(2.0 * s.final_cost / static_cast<double>(n));
      if (!s.IsSolutionUsable() || (best.ok && rmse >= best.rmse)) continue;
      best.ok = true;
      best.gain = p[0];
      best.tau_s = p[1];
      best.delay_s = p[2];
      best.offset = p[3];
      best.rmse = rmse;
      ceres::Covariance::Options co;
      co.algorithm_type = ceres::DENSE_SVD;
      co.null_space_rank = -1;
      ceres::Covariance cov(co);
      std::vector<std::pair<const double*, const double*>> blocks = {{p, p}};
      if (cov.Compute(blocks, &problem)) {
        double m[16];
        cov.GetCovarianceBlock(p, p, m);
        const double s2 = 2.0 * s.final_cost / static_cast<double>(n - 4);  // residual variance
        best.gain_se = std::sqrt(std::max(0.0, m[0]) * s2);
        best.tau_se = std::sqrt(std::max(0.0, m[5]) * s2);
        best.delay_se = std::sqrt(std::max(0.0, m[10]) * s2);
      }
    }
  }
  if (best.ok) best.fit_percent = 100.0 * (1.0 - best.rmse / std::sqrt(sy / static_cast<double>(n)));
  else if (best.message.empty()) best.message = "no start converged";
  return best;
}

}  // namespace flight::modelfit
