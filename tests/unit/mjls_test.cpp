// Mean-square stability of Markov jump linear systems (mjls.hpp) on cases with closed forms.
#include "flight/control/mjls.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

namespace fc = flight::control;

namespace {

Eigen::MatrixXd scalar(double a) { return Eigen::MatrixXd::Constant(1, 1, a); }

// x+ = a0 x with probability 1 - p, a1 x with probability p: E x^2 scales by (1 - p) a0^2 + p a1^2,
// so the threshold is p* = (1 - a0^2) / (a1^2 - a0^2).
TEST(Mjls, ScalarBernoulliThresholdInClosedForm) {
  const double a0 = 0.5, a1 = 2.0;
  const std::array<Eigen::MatrixXd, 2> modes{scalar(a0), scalar(a1)};
  for (double p : {0.0, 0.1, 0.3, 0.9})
    EXPECT_NEAR(fc::hold_loss_radius(modes, p), (1 - p) * a0 * a0 + p * a1 * a1, 1e-12) << p;
  EXPECT_NEAR(fc::hold_loss_threshold(modes, 1e-9), (1 - a0 * a0) / (a1 * a1 - a0 * a0), 1e-8);
  // Deadbeat when received (a0 = 0): the classic p < 1 / a1^2.
  EXPECT_NEAR(fc::hold_loss_threshold({scalar(0.0), scalar(3.0)}, 1e-9), 1.0 / 9.0, 1e-8);
}

// A Markov chain that is not i.i.d.: the operator is [[P00 a0^2, P10 a1^2], [P01 a0^2, P11 a1^2]].
TEST(Mjls, ScalarMarkovChainRadiusInClosedForm) {
  const double a0 = 0.6, a1 = 1.5;
  Eigen::MatrixXd P(2, 2);
  P << 0.9, 0.1, 0.5, 0.5;
  const double m00 = P(0, 0) * a0 * a0, m01 = P(1, 0) * a1 * a1, m10 = P(0, 1) * a0 * a0, m11 = P(1, 1) * a1 * a1;
  const double tr = m00 + m11, det = m00 * m11 - m01 * m10;
  const double rho = 0.5 * (tr + std::sqrt(tr * tr - 4 * det));
  EXPECT_NEAR(fc::mjls_second_moment_radius({scalar(a0), scalar(a1)}, P), rho, 1e-12);
  Eigen::MatrixXd bad(2, 2);
  bad << 0.9, 0.2, 0.5, 0.5;
  EXPECT_THROW(fc::mjls_second_moment_radius({scalar(a0), scalar(a1)}, bad), std::invalid_argument);
}

// Hold-last-value on an unstable scalar plant: the threshold from the operator's radius agrees
// with iterating the second moment E[z z'] directly, sum_i p_i A_i Z A_i', no Kronecker products.
TEST(Mjls, HoldLastValueThresholdAgreesWithTheSecondMomentRecursion) {
  const Eigen::MatrixXd A = scalar(1.2), B = scalar(1.0), K = scalar(1.0);  // received: x+ = 0.2 x
  const auto modes = fc::hold_last_value_modes(A, B, K);
  EXPECT_NEAR(modes[0](0, 0), 0.2, 1e-15);
  const double p_star = fc::hold_loss_threshold(modes, 1e-7);
  EXPECT_GT(p_star, 0.0);
  EXPECT_LT(p_star, 1.0);
  auto growth = [&](double p) {
    Eigen::MatrixXd Z = Eigen::MatrixXd::Identity(2, 2);
    for (int k = 0; k < 4000; ++k) Z = (1 - p) * modes[0] * Z * modes[0].transpose() + p * modes[1] * Z * modes[1].transpose();
    return Z.trace();
  };
  EXPECT_LT(growth(p_star - 0.02), 1e-3);
  EXPECT_GT(growth(p_star + 0.02), 1e3);
  // A stable plant under hold stays mean-square stable at any loss short of all.
  EXPECT_EQ(fc::hold_loss_threshold(fc::hold_last_value_modes(scalar(0.5), B, scalar(0.3))), 1.0);
}

// The radius is computed on symmetric matrices; against the full Kronecker operator (block
// (j, i) = P(i, j) A_i (x) A_i) built here, on random modes, i.i.d. and Markov.
TEST(Mjls, SymmetricReductionHasTheKroneckerRadius) {
  std::srand(7);
  const std::vector<Eigen::MatrixXd> modes = {Eigen::MatrixXd::Random(3, 3), 1.3 * Eigen::MatrixXd::Random(3, 3)};
  for (const bool markov : {false, true}) {
    Eigen::MatrixXd P(2, 2);
    if (markov) P << 0.8, 0.2, 0.4, 0.6;
    else P << 0.7, 0.3, 0.7, 0.3;
    Eigen::MatrixXd full = Eigen::MatrixXd::Zero(18, 18);
    for (int i = 0; i < 2; ++i) {
      Eigen::MatrixXd k(9, 9);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) k.block(r * 3, c * 3, 3, 3) = modes[static_cast<size_t>(i)](r, c) * modes[static_cast<size_t>(i)];
      for (int j = 0; j < 2; ++j) full.block(j * 9, i * 9, 9, 9) = P(i, j) * k;
    }
    const double rho = Eigen::EigenSolver<Eigen::MatrixXd>(full, false).eigenvalues().cwiseAbs().maxCoeff();
    EXPECT_NEAR(fc::mjls_second_moment_radius(modes, P), rho, 1e-9 * rho) << markov;
  }
}

}  // namespace
