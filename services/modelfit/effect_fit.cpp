#include "effect_fit.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <Eigen/Eigenvalues>
#include <ceres/ceres.h>

namespace flight::modelfit {

namespace fm = flight::model;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Ceres residual block over the whole recording: the motor dynamics couple every interval to the
// ones before it, so the replay is one function of the parameters, differentiated numerically.
struct ReplayCost {
  const Replay* r;
  const std::vector<const EffectSpec*>* set;
  const Weights* w;
  const std::vector<size_t>* rows;  // flattened (channel * n + k) indices that count
  std::vector<double> full;         // every parameter; the free ones are overwritten from p
  std::vector<size_t> free;         // indices of the fitted ones in full
  mutable std::vector<double> res;

  bool operator()(double const* const* p, double* out) const {
    std::vector<double> v = full;
    for (size_t i = 0; i < free.size(); ++i) v[free[i]] = p[0][i];
    residual(*r, effects_of(*set, v), res);
    for (size_t i = 0; i < rows->size(); ++i) {
      const size_t at = (*rows)[i];
      out[i] = res[at] / w->sigma[at / r->n];
    }
    return true;
  }
};

std::vector<size_t> fitted_rows(const Replay& r, const std::vector<uint8_t>& mask) {
  std::vector<size_t> rows;
  for (int c = 0; c < r.channels; ++c)
    for (size_t k = 0; k < r.n; ++k)
      if (r.valid[k] && mask[k]) rows.push_back(static_cast<size_t>(c) * r.n + k);
  return rows;
}

}  // namespace

Weights noise_floor(const Replay& r, const std::vector<double>& res) {
  Weights w;
  const auto nc = static_cast<size_t>(r.channels);
  w.sigma.resize(nc);
  std::vector<double> rms(nc, 0.0);
  for (size_t c = 0; c < nc; ++c) {
    std::vector<double> d;
    double ms = 0.0;
    const size_t lag = c < r.noise_lag.size() ? static_cast<size_t>(r.noise_lag[c]) : 1;
    for (size_t k = 0; k + lag < r.n; ++k) {
      if (!r.valid[k] || !r.valid[k + lag]) continue;
      d.push_back(res[c * r.n + k + lag] - res[c * r.n + k]);
      const double m = r.measured(static_cast<int>(c), k);
      ms += m * m;
    }
    const double med = median(d);
    for (double& x : d) x = std::abs(x - med);
    rms[c] = d.empty() ? 1.0 : std::sqrt(ms / static_cast<double>(d.size()));
    w.sigma[c] = 1.4826 * median(d) / std::sqrt(2.0);
  }
  // Noise-free data (a simulator's truth) would give almost zero, and then the replay's own
  // discretisation error (midpoint attitude, trapezoidal mean of w^2) would pass for physics. That
  // error is of the order of 0.1 % of the largest signal of the channel's kind (a force axis that
  // carries no load gets its floor from the one that carries the thrust).
  auto group_floor = [&](size_t from, size_t to) {
    double top = 0.0;
    for (size_t c = from; c < to && c < nc; ++c) top = std::max(top, rms[c]);
    for (size_t c = from; c < to && c < nc; ++c) w.sigma[c] = std::max(w.sigma[c], 1e-3 * top + 1e-12);
  };
  group_floor(0, kForceChannels);
  group_floor(kForceChannels, kWrenchChannels);
  group_floor(kWrenchChannels, nc);
  return w;
}

fm::ModelEffects effects_of(const std::vector<const EffectSpec*>& set, const std::vector<double>& p) {
  fm::ModelEffects e;
  size_t at = 0;
  for (const auto* s : set) {
    s->apply(p.data() + at, e);
    at += s->params.size();
  }
  return e;
}

double chi2(const Replay& r, const fm::ModelEffects& e, const Weights& w, const std::vector<uint8_t>& mask,
            size_t* count) {
  std::vector<double> res;
  residual(r, e, res);
  double s = 0.0;
  size_t n = 0;
  for (int c = 0; c < r.channels; ++c)
    for (size_t k = 0; k < r.n; ++k)
      if (r.valid[k] && mask[k]) {
        const double x = res[static_cast<size_t>(c) * r.n + k] / w.sigma[static_cast<size_t>(c)];
        s += x * x;
        ++n;
      }
  if (count) *count = n;
  return s;
}

FitResult fit_effects(const Replay& r, const std::vector<const EffectSpec*>& set, const Weights& w,
                      const std::vector<uint8_t>& mask, const FitOptions& opts) {
  FitResult best;
  const std::vector<size_t> rows = fitted_rows(r, mask);
  size_t np = 0;
  for (const auto* s : set) np += s->params.size();
  if (rows.size() <= np) {
    best.message = "too few samples to fit";
    return best;
  }
  // Starting points: the given ones, or the cartesian product of each effect's catalogue starts.
  std::vector<std::vector<double>> starts;
  if (!opts.start.empty()) {
    std::vector<double> s;
    for (const auto& v : opts.start) s.insert(s.end(), v.begin(), v.end());
    starts.push_back(s);
  } else {
    starts.push_back({});
    for (const auto* e : set) {
      std::vector<std::vector<double>> next;
      for (const auto& prefix : starts)
        for (const auto& st : e->starts) {
          auto v = prefix;
          v.insert(v.end(), st.begin(), st.end());
          next.push_back(v);
        }
      starts = next;
    }
  }
  // Held parameters (a motor's index, a battery's voltage) keep their start value; the rest are fitted.
  std::vector<size_t> free;
  std::vector<const ParamSpec*> specs;
  for (const auto* e : set)
    for (const auto& p : e->params) specs.push_back(&p);
  for (size_t i = 0; i < specs.size(); ++i)
    if (!specs[i]->fixed) free.push_back(i);
  std::vector<double> base, moved;
  for (auto x : starts) {
    for (size_t i : free) x[i] = std::clamp(x[i], specs[i]->lower, specs[i]->upper);
    std::vector<double> y(free.size());
    for (size_t i = 0; i < free.size(); ++i) y[i] = x[free[i]];
    const size_t nf = free.size();
    // Channels the set cannot move (drag leaves the torques and rotor speeds alone) add the same
    // chi-square whatever the parameters: they are left out of the problem, which shrinks the
    // Jacobian and the work per evaluation, and their part is added back to the chi-square.
    std::vector<uint8_t> touched(static_cast<size_t>(r.channels), 0);
    residual(r, effects_of(set, x), base);
    for (size_t i : free) {
      auto xp = x;
      const double step = 0.05 * (specs[i]->upper - specs[i]->lower);
      xp[i] = x[i] + step <= specs[i]->upper ? x[i] + step : x[i] - step;
      residual(r, effects_of(set, xp), moved);
      for (size_t c = 0; c < touched.size(); ++c)
        for (size_t k = 0; k < r.n && !touched[c]; ++k)
          if (moved[c * r.n + k] != base[c * r.n + k]) touched[c] = 1;
    }
    std::vector<size_t> live;
    double chi2_fixed = 0.0;
    for (size_t at : rows) {
      if (touched[at / r.n]) {
        live.push_back(at);
      } else {
        const double z = base[at] / w.sigma[at / r.n];
        chi2_fixed += z * z;
      }
    }
    if (live.size() <= nf) {
      live = rows;
      chi2_fixed = 0.0;
    }
    ceres::Problem problem;
    auto* cost = new ceres::DynamicNumericDiffCostFunction<ReplayCost, ceres::CENTRAL>(
        new ReplayCost{&r, &set, &w, &live, x, free, {}});
    cost->AddParameterBlock(static_cast<int>(nf));
    cost->SetNumResiduals(static_cast<int>(live.size()));
    problem.AddResidualBlock(cost, nullptr, y.data());
    for (size_t i = 0; i < nf; ++i) {
      problem.SetParameterLowerBound(y.data(), static_cast<int>(i), specs[free[i]]->lower);
      problem.SetParameterUpperBound(y.data(), static_cast<int>(i), specs[free[i]]->upper);
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = opts.max_iterations;
    so.logging_type = ceres::SILENT;
    so.function_tolerance = 1e-10;
    so.parameter_tolerance = 1e-10;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    const double c2_live = 2.0 * summary.final_cost;
    const double c2 = c2_live + chi2_fixed;
    if (!summary.IsSolutionUsable()) {
      if (!best.ok) best.message = summary.message;
      continue;
    }
    if (best.ok && c2 >= best.chi2) continue;
    for (size_t i = 0; i < nf; ++i) x[free[i]] = y[i];
    best.ok = true;
    best.params = x;
    best.chi2 = c2;
    best.residuals = rows.size();
    best.effects = effects_of(set, x);
    // A held parameter has no error: it was not estimated.
    best.stderr_.assign(np, 0.0);
    for (size_t i : free) best.stderr_[i] = std::numeric_limits<double>::quiet_NaN();
    if (opts.covariance && nf > 0) {
      // Covariance (J^T J)^+ from the Jacobian at the optimum, the pseudo-inverse dropping
      // directions 1e14 times weaker than the strongest (what Ceres' DENSE_SVD covariance does,
      // without the SVD of the whole tall Jacobian, which took a tenth of the diagnosis).
      ceres::CRSMatrix jac;
      if (problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr, nullptr, &jac)) {
        Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nf), static_cast<Eigen::Index>(nf));
        for (int row = 0; row < jac.num_rows; ++row)
          for (int a = jac.rows[static_cast<size_t>(row)]; a < jac.rows[static_cast<size_t>(row) + 1]; ++a)
            for (int b = jac.rows[static_cast<size_t>(row)]; b < jac.rows[static_cast<size_t>(row) + 1]; ++b)
              jtj(jac.cols[static_cast<size_t>(a)], jac.cols[static_cast<size_t>(b)]) +=
                  jac.values[static_cast<size_t>(a)] * jac.values[static_cast<size_t>(b)];
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jtj);
        const Eigen::VectorXd lambda = eig.eigenvalues();
        const double top = lambda.maxCoeff();
        Eigen::VectorXd inv = Eigen::VectorXd::Zero(lambda.size());
        for (Eigen::Index i = 0; i < lambda.size(); ++i)
          if (top > 0.0 && lambda[i] > 1e-14 * top) inv[i] = 1.0 / lambda[i];
        const Eigen::MatrixXd cov = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
        const double reduced = c2_live / static_cast<double>(live.size() - nf);
        for (size_t i = 0; i < nf; ++i)
          best.stderr_[free[i]] =
              std::sqrt(std::max(0.0, cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i))) * std::max(1.0, reduced));
      }
    }
  }
  return best;
}

}  // namespace flight::modelfit
