// Mixer: wrench -> rotor speeds through the pseudo-inverse of allocation(), with clamping.
#include "flight/model/mixer.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <gtest/gtest.h>

namespace fm = flight::model;

namespace {

using Layout = std::tuple<fm::RotorLayout, int>;

fm::VehicleModel model_for(const Layout& l) {
  fm::VehicleModel m;
  m.layout = std::get<0>(l);
  m.rotor_count = std::get<1>(l);
  return m;
}

class MixerRoundTrip : public ::testing::TestWithParam<Layout> {};

// allocation() maps w^2 to the wrench; mix() must map it back. With four rotors A is square and
// any speed vector comes back. With six or eight rotors A has a null space and mix() returns the
// minimum-norm solution, so only w^2 in the row space of A comes back: build w^2 = A^T c.
TEST_P(MixerRoundTrip, WrenchOfSpeedsMixesBackToTheSpeeds) {
  const fm::VehicleModel m = model_for(GetParam());
  ASSERT_EQ(fm::validate(m), "");
  const auto a = m.allocation();
  const int n = m.rotor_count;
  Eigen::VectorXd w(n);
  if (n == 4) {
    w << 400.0, 455.0, 420.0, 470.0;
  } else {
    const double hover_sq = m.hover_rotor_speed() * m.hover_rotor_speed();
    // c chosen so that w^2 stays near hover: thrust part plus modest roll, pitch, yaw parts.
    const Eigen::Vector4d c(hover_sq / m.k_thrust, 0.05 * hover_sq / (m.arm_length_m * m.k_thrust),
                            -0.04 * hover_sq / (m.arm_length_m * m.k_thrust), 0.03 * hover_sq / m.k_drag);
    const Eigen::VectorXd sq = a.transpose() * c;
    ASSERT_GT(sq.minCoeff(), 0.0);
    w = sq.cwiseSqrt();
  }
  ASSERT_LT(w.maxCoeff(), m.rotor_speed_max_radps);
  const Eigen::Vector4d wrench = a * w.cwiseProduct(w);

  const fm::Mixer mixer(m);
  ASSERT_EQ(mixer.rotor_count(), n);
  std::array<double, fm::kMaxRotors> out{};
  EXPECT_TRUE(mixer.mix(wrench, out.data()));
  for (int i = 0; i < n; ++i) EXPECT_NEAR(out[static_cast<size_t>(i)], w[i], 1e-9) << "rotor " << i + 1;
}

// For any layout the mixed speeds reproduce the requested wrench (A A^+ = I).
TEST_P(MixerRoundTrip, MixedSpeedsProduceTheRequestedWrench) {
  const fm::VehicleModel m = model_for(GetParam());
  const fm::Mixer mixer(m);
  const double weight = m.mass_kg * m.gravity_mps2;
  const Eigen::Vector4d wrench(1.1 * weight, 0.05, -0.08, 0.01);
  std::array<double, fm::kMaxRotors> out{};
  ASSERT_TRUE(mixer.mix(wrench, out.data()));
  Eigen::VectorXd sq(m.rotor_count);
  for (int i = 0; i < m.rotor_count; ++i) sq[i] = out[static_cast<size_t>(i)] * out[static_cast<size_t>(i)];
  const Eigen::Vector4d got = m.allocation() * sq;
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[k], wrench[k], 1e-9 * weight) << "component " << k;
}

// Pure thrust at the weight gives every rotor the hover speed.
TEST_P(MixerRoundTrip, WeightMixesToHoverSpeed) {
  const fm::VehicleModel m = model_for(GetParam());
  const fm::Mixer mixer(m);
  std::array<double, fm::kMaxRotors> out{};
  ASSERT_TRUE(mixer.mix({m.mass_kg * m.gravity_mps2, 0, 0, 0}, out.data()));
  for (int i = 0; i < m.rotor_count; ++i) EXPECT_NEAR(out[static_cast<size_t>(i)], m.hover_rotor_speed(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Layouts, MixerRoundTrip,
                         ::testing::Values(Layout{fm::RotorLayout::plus, 4}, Layout{fm::RotorLayout::x, 4},
                                           Layout{fm::RotorLayout::plus, 6}, Layout{fm::RotorLayout::x, 6},
                                           Layout{fm::RotorLayout::plus, 8}, Layout{fm::RotorLayout::x, 8}),
                         [](const auto& param_info) {
                           return std::string(std::get<0>(param_info.param) == fm::RotorLayout::plus ? "plus" : "x") +
                                  std::to_string(std::get<1>(param_info.param));
                         });

class MixerClamp : public ::testing::Test {
 protected:
  MixerClamp() {
    m.rotor_speed_min_radps = 100.0;
    m.rotor_speed_max_radps = 800.0;
  }
  void expect_in_range(const std::array<double, fm::kMaxRotors>& out) const {
    for (int i = 0; i < m.rotor_count; ++i) {
      EXPECT_TRUE(std::isfinite(out[static_cast<size_t>(i)])) << "rotor " << i + 1;
      EXPECT_GE(out[static_cast<size_t>(i)], m.rotor_speed_min_radps) << "rotor " << i + 1;
      EXPECT_LE(out[static_cast<size_t>(i)], m.rotor_speed_max_radps) << "rotor " << i + 1;
    }
  }
  fm::VehicleModel m;
};

TEST_F(MixerClamp, TooMuchThrustSaturatesAtMax) {
  const fm::Mixer mixer(m);
  std::array<double, fm::kMaxRotors> out{};
  EXPECT_FALSE(mixer.mix({10.0 * m.mass_kg * m.gravity_mps2, 0, 0, 0}, out.data()));
  expect_in_range(out);
  EXPECT_DOUBLE_EQ(out[0], m.rotor_speed_max_radps);
}

TEST_F(MixerClamp, NegativeThrustSaturatesAtMin) {
  const fm::Mixer mixer(m);
  std::array<double, fm::kMaxRotors> out{};
  EXPECT_FALSE(mixer.mix({-5.0, 0, 0, 0}, out.data()));
  expect_in_range(out);
  EXPECT_DOUBLE_EQ(out[0], m.rotor_speed_min_radps);
}

// A large roll request drives rotor 2 up and rotor 4 down, past both limits.
TEST_F(MixerClamp, LargeTorqueClampsBothEnds) {
  const fm::Mixer mixer(m);
  std::array<double, fm::kMaxRotors> out{};
  EXPECT_FALSE(mixer.mix({m.mass_kg * m.gravity_mps2, 5.0, 0, 0}, out.data()));
  expect_in_range(out);
  EXPECT_DOUBLE_EQ(out[1], m.rotor_speed_max_radps);
  EXPECT_DOUBLE_EQ(out[3], m.rotor_speed_min_radps);
}

// A NaN (or infinite) request must never reach the motors as NaN, and is not a "clean" mix.
TEST_F(MixerClamp, NonFiniteWrenchGivesFiniteSpeeds) {
  const fm::Mixer mixer(m);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector4d& w : {Eigen::Vector4d(nan, 0, 0, 0), Eigen::Vector4d(5, nan, nan, nan),
                                   Eigen::Vector4d(inf, 0, 0, 0), Eigen::Vector4d(5, -inf, 0, 0)}) {
    std::array<double, fm::kMaxRotors> out{};
    EXPECT_FALSE(mixer.mix(w, out.data())) << w.transpose();
    expect_in_range(out);
  }
}

}  // namespace
