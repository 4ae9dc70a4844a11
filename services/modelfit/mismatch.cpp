#include "mismatch.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace flight::modelfit {

std::vector<double> window_mean(const std::vector<double>& x, const std::vector<uint8_t>& valid, size_t w) {
  const size_t n = x.size();
  std::vector<double> sum(n + 1, 0.0), cnt(n + 1, 0.0);
  for (size_t k = 0; k < n; ++k) {
    sum[k + 1] = sum[k] + (valid[k] ? x[k] : 0.0);
    cnt[k + 1] = cnt[k] + (valid[k] ? 1.0 : 0.0);
  }
  std::vector<double> out(n, 0.0);
  const size_t h = w / 2;
  for (size_t k = 0; k < n; ++k) {
    const size_t a = k > h ? k - h : 0, b = std::min(n, k + h + 1);
    const double c = cnt[b] - cnt[a];
    out[k] = c > 0 ? (sum[b] - sum[a]) / c : 0.0;
  }
  return out;
}

namespace {

// Area under the ROC curve of score separating inside (1) from outside (0): the probability that a
// random inside sample scores higher than a random outside one (Mann-Whitney U / n1 n0).
double auc(const std::vector<double>& score, const std::vector<int>& label) {
  std::vector<size_t> idx;
  for (size_t i = 0; i < score.size(); ++i)
    if (label[i] >= 0) idx.push_back(i);
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return score[a] < score[b]; });
  double rank_sum = 0.0, n1 = 0.0, n0 = 0.0;
  for (size_t i = 0; i < idx.size();) {
    size_t j = i;
    while (j < idx.size() && score[idx[j]] == score[idx[i]]) ++j;
    const double mid_rank = 0.5 * static_cast<double>(i + j - 1) + 1.0;  // ties share their mean rank
    for (size_t q = i; q < j; ++q)
      if (label[idx[q]] == 1) rank_sum += mid_rank, n1 += 1;
      else n0 += 1;
    i = j;
  }
  if (n1 == 0 || n0 == 0) return 0.5;
  return (rank_sum - n1 * (n1 + 1) / 2) / (n1 * n0);
}

struct RegimeVariable {
  const char* high;
  const char* low;
  const char* key;
  std::vector<double> value;
};

std::vector<RegimeVariable> regime_variables(const Replay& r) {
  const FlightLog& log = *r.log;
  std::vector<RegimeVariable> v = {{"high altitude", "low altitude", "altitude_m", {}},
                                   {"high speed", "low speed", "speed_mps", {}},
                                   {"fast command changes", "steady commands", "command_rate_radps2", {}},
                                   {"late in the flight", "early in the flight", "time_s", {}},
                                   {"high thrust", "low thrust", "thrust_command", {}}};
  for (auto& x : v) x.value.resize(r.n);
  for (size_t k = 0; k < r.n; ++k) {
    v[0].value[k] = r.z_mid[k];
    v[1].value[k] = r.v_body[k].norm();
    double rate = 0.0, thrust = 0.0;
    for (int i = 0; i < r.nominal.rotor_count; ++i) {
      const auto ii = static_cast<size_t>(i);
      rate += std::abs(log.command[k + 1][ii] - log.command[k][ii]) / r.dt[k];
      thrust += log.command[k][ii] * log.command[k][ii];
    }
    v[2].value[k] = rate;
    v[3].value[k] = r.t_mid[k];
    v[4].value[k] = thrust;
  }
  // Command rate is spiky: judge it over the same short window as the residual.
  v[2].value = window_mean(v[2].value, r.valid, std::max<size_t>(1, static_cast<size_t>(0.05 / r.mean_dt)));
  return v;
}

}  // namespace

std::vector<RegimeSeries> regime_series(const Replay& r) {
  std::vector<RegimeSeries> out;
  for (auto& v : regime_variables(r)) out.push_back({v.key, std::move(v.value)});
  return out;
}

std::vector<ChannelMismatch> locate(const Replay& r, const std::vector<double>& res, const Weights& w,
                                    double window_s, double threshold) {
  const size_t win = std::max<size_t>(1, static_cast<size_t>(std::lround(window_s / r.mean_dt)));
  const auto regimes = regime_variables(r);
  std::vector<ChannelMismatch> out;
  for (int c = 0; c < r.channels; ++c) {
    const std::vector<double> x(res.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(c) * r.n),
                                res.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(c + 1) * r.n));
    const auto s = window_mean(x, r.valid, win);
    // White noise of floor sigma averages down by sqrt(window); the threshold stands above that.
    const double limit = threshold * w.sigma[static_cast<size_t>(c)] / std::sqrt(static_cast<double>(win));
    std::vector<int> label(r.n, -1);
    size_t inside = 0, valid = 0;
    for (size_t k = 0; k < r.n; ++k) {
      if (!r.valid[k]) continue;
      label[k] = std::abs(s[k]) > limit ? 1 : 0;
      inside += static_cast<size_t>(label[k]);
      ++valid;
    }
    ChannelMismatch m;
    m.channel = r.names[static_cast<size_t>(c)];
    // Segments: runs above the limit, joined across gaps shorter than the window, kept when at least
    // a window long.
    size_t k = 0;
    while (k < r.n) {
      if (label[k] != 1) {
        ++k;
        continue;
      }
      size_t end = k, gap = 0;
      for (size_t j = k; j < r.n && gap <= win; ++j) {
        if (label[j] == 1) end = j, gap = 0;
        else ++gap;
      }
      if (end - k + 1 >= win) m.segments.emplace_back(r.log->t[k], r.log->t[end + 1]);
      k = end + 1;
    }
    if (m.segments.empty()) continue;
    m.fraction = valid ? static_cast<double>(inside) / static_cast<double>(valid) : 0.0;
    double best = 0.0;
    for (const auto& g : regimes) {
      const double a = auc(g.value, label);
      if (std::abs(a - 0.5) > best) {
        best = std::abs(a - 0.5);
        m.regime = a > 0.5 ? g.high : g.low;
        m.regime_variable = g.key;
        m.regime_auc = a > 0.5 ? a : 1.0 - a;
      }
    }
    if (m.regime.empty()) m.regime = "throughout the flight";
    else if (m.fraction > 0.8) m.regime = "throughout the flight (most of all: " + m.regime + ")";
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace flight::modelfit
