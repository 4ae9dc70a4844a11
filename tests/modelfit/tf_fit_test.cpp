// flight-fit tf: from noisy data generated with seed 000's STF(s) = 11.7 e^(-0.7 s) / (1.6 s + 1)
// the first-order-plus-dead-time fit recovers K, tau and L within 5 %.
#include "tf_fit.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace mf = flight::modelfit;

namespace {

// A random staircase input (levels held 1..4 s) sampled at 50 Hz for 60 s, and the plant's output
// simulated on a 10x finer grid (so the data do not come from the fitter's own discretisation).
struct Data {
  std::vector<double> t, u, y;
};

Data generate(uint64_t seed, double noise) {
  const double K = 11.7, tau = 1.6, L = 0.7, fs = 50.0, fine = 10.0;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> level(0.0, 1.0), hold(1.0, 4.0);
  std::normal_distribution<double> n(0.0, noise);
  Data d;
  std::vector<double> tf, uf;
  double next = 0.0, u = 0.0;
  for (size_t k = 0; k < static_cast<size_t>(60.0 * fs * fine); ++k) {
    const double t = static_cast<double>(k) / (fs * fine);
    if (t >= next) u = level(rng), next = t + hold(rng);
    tf.push_back(t);
    uf.push_back(u);
  }
  // Euler on the fine grid with the input looked up L earlier.
  const double h = 1.0 / (fs * fine);
  const auto lag = static_cast<size_t>(std::lround(L / h));
  double x = 0.0;
  for (size_t k = 0; k < tf.size(); ++k) {
    if (k % static_cast<size_t>(fine) == 0) {
      d.t.push_back(tf[k]);
      d.u.push_back(uf[k]);
      d.y.push_back(x + n(rng));
    }
    const double ud = k >= lag ? uf[k - lag] : 0.0;
    x += h * (K * ud - x) / tau;
  }
  return d;
}

TEST(TfFit, RecoversSeed000SpeedLoopWithin5Percent) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    const auto d = generate(seed, 0.3);  // noise std 0.3: 2.6 % of the output range 0 .. 11.7
    const auto f = mf::fit_fopdt(d.t, d.u, d.y);
    ASSERT_TRUE(f.ok) << f.message;
    std::printf("seed %llu: K %.4f tau %.4f L %.4f (fit %.1f %%)\n", static_cast<unsigned long long>(seed), f.gain,
                f.tau_s, f.delay_s, f.fit_percent);
    EXPECT_NEAR(f.gain, 11.7, 0.05 * 11.7);
    EXPECT_NEAR(f.tau_s, 1.6, 0.05 * 1.6);
    EXPECT_NEAR(f.delay_s, 0.7, 0.05 * 0.7);
    EXPECT_GT(f.gain_se, 0.0);
  }
}

// The model's own simulation: a unit step after the dead time reaches 1 - 1/e of K after tau.
TEST(TfFit, SimulationMatchesTheStepResponse) {
  std::vector<double> t, u;
  for (int k = 0; k <= 1000; ++k) t.push_back(k * 0.01), u.push_back(1.0);
  const auto y = mf::simulate_fopdt(t, u, 2.0, 1.5, 0.5, 0.0);
  EXPECT_NEAR(y[50], 0.0, 1e-12);                              // t = 0.5: still dead
  EXPECT_NEAR(y[200], 2.0 * (1 - std::exp(-1.0)), 1e-9);       // t = L + tau
}

}  // namespace
