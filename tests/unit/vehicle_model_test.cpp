// VehicleModel: hover speed, allocation matrix, and the model file parser.
#include "flight/model/vehicle_model.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <string>
#include <gtest/gtest.h>
#include <unistd.h>

namespace fm = flight::model;

namespace {

// Seed 001 Table I lists w = 429 rad/s for m 0.996 kg, k_th 1.32922e-5, four rotors (eq. 9).
TEST(VehicleModel, HoverRotorSpeedMatchesSeed001TableI) {
  const fm::VehicleModel m;
  EXPECT_NEAR(m.hover_rotor_speed(), 429.0, 429.0 * 0.005);
  // And it is exactly the speed whose total thrust equals the weight.
  const double w = m.hover_rotor_speed();
  EXPECT_NEAR(m.rotor_count * m.k_thrust * w * w, m.mass_kg * m.gravity_mps2, 1e-12);
}

// The header documents the "plus" rows term by term; check each entry against it.
TEST(VehicleModel, PlusAllocationMatchesHeaderFormulas) {
  const fm::VehicleModel m;
  const auto a = m.allocation();
  ASSERT_EQ(a.rows(), 4);
  ASSERT_EQ(a.cols(), 4);
  const double lk = m.arm_length_m * m.k_thrust, kd = m.k_drag;
  const double expected[4][4] = {
      {m.k_thrust, m.k_thrust, m.k_thrust, m.k_thrust},
      {0.0, lk, 0.0, -lk},    // roll  = L k_th (w2^2 - w4^2)
      {-lk, 0.0, lk, 0.0},    // pitch = L k_th (w3^2 - w1^2)
      {kd, -kd, kd, -kd},     // yaw   = k_d (w1^2 - w2^2 + w3^2 - w4^2)
  };
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_DOUBLE_EQ(a(r, c), expected[r][c]) << "row " << r << " col " << c;
}

// "x" layout as documented: rotor 1 front-right (x > 0, y < 0) on the 45 deg diagonal, then
// counter-clockwise seen from above: front-left, rear-left, rear-right. Arm projections L/sqrt(2).
TEST(VehicleModel, XAllocationPutsRotorOneFrontRight) {
  fm::VehicleModel m;
  m.layout = fm::RotorLayout::x;
  const auto a = m.allocation();
  const double d = m.arm_length_m * m.k_thrust / std::sqrt(2.0);
  // (x, y) signs per rotor: (+,-), (+,+), (-,+), (-,-).
  const double roll[4] = {-d, d, d, -d};    // tau_x = y F
  const double pitch[4] = {-d, -d, d, d};   // tau_y = -x F
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(a(1, i), roll[i], 1e-15) << "rotor " << i + 1;
    EXPECT_NEAR(a(2, i), pitch[i], 1e-15) << "rotor " << i + 1;
    EXPECT_DOUBLE_EQ(a(3, i), (i % 2 == 0 ? 1.0 : -1.0) * m.k_drag) << "rotor " << i + 1;
  }
  // Whatever the layout, the rotors' torques cancel at equal speeds (hover is trimmed).
  for (int r = 1; r < 4; ++r) EXPECT_NEAR(a.row(r).sum(), 0.0, 1e-18);
}

TEST(VehicleModel, DefaultModelIsValid) { EXPECT_EQ(fm::validate(fm::VehicleModel{}), ""); }

constexpr const char* kGoodModel = R"(
name: test_hex
description: a hexarotor used by the unit tests
mass_kg: 1.5
gravity_mps2: 9.80665
arm_length_m: 0.3
inertia_kgm2: [0.011, 0.012, 0.021]
k_thrust: 1.5e-5
k_drag: 1.1e-6
motor_time_constant_s: 0.03
rotor_speed_min_radps: 50
rotor_speed_max_radps: 1000
rotor_count: 6
layout: x
)";

TEST(ParseVehicleModel, GoodFileSetsEveryField) {
  fm::VehicleModel m;
  ASSERT_EQ(fm::parse_vehicle_model(kGoodModel, m), "");
  EXPECT_EQ(m.name, "test_hex");
  EXPECT_DOUBLE_EQ(m.mass_kg, 1.5);
  EXPECT_DOUBLE_EQ(m.gravity_mps2, 9.80665);
  EXPECT_DOUBLE_EQ(m.arm_length_m, 0.3);
  EXPECT_DOUBLE_EQ(m.inertia_kgm2.x(), 0.011);
  EXPECT_DOUBLE_EQ(m.inertia_kgm2.y(), 0.012);
  EXPECT_DOUBLE_EQ(m.inertia_kgm2.z(), 0.021);
  EXPECT_DOUBLE_EQ(m.k_thrust, 1.5e-5);
  EXPECT_DOUBLE_EQ(m.k_drag, 1.1e-6);
  EXPECT_DOUBLE_EQ(m.motor_time_constant_s, 0.03);
  EXPECT_DOUBLE_EQ(m.rotor_speed_min_radps, 50.0);
  EXPECT_DOUBLE_EQ(m.rotor_speed_max_radps, 1000.0);
  EXPECT_EQ(m.rotor_count, 6);
  EXPECT_EQ(m.layout, fm::RotorLayout::x);
}

// Keys that are left out keep the defaults (seed 001 Table I).
TEST(ParseVehicleModel, MissingKeysKeepDefaults) {
  fm::VehicleModel m;
  ASSERT_EQ(fm::parse_vehicle_model("mass_kg: 1.1\n", m), "");
  EXPECT_DOUBLE_EQ(m.mass_kg, 1.1);
  EXPECT_DOUBLE_EQ(m.k_thrust, 1.32922e-5);
  EXPECT_EQ(m.layout, fm::RotorLayout::plus);
}

struct BadCase {
  const char* what;
  const char* yaml;
  const char* must_mention;  // the error has to name the offending key or value
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.what; }


class ParseVehicleModelError : public ::testing::TestWithParam<BadCase> {};

TEST_P(ParseVehicleModelError, ReturnsErrorNamingTheProblem) {
  const BadCase& c = GetParam();
  fm::VehicleModel m;
  m.name = "untouched";
  const std::string err = fm::parse_vehicle_model(c.yaml, m);
  ASSERT_FALSE(err.empty()) << c.what;
  EXPECT_NE(err.find(c.must_mention), std::string::npos) << c.what << ": '" << err << "'";
  // A rejected file must not half-fill the output.
  EXPECT_EQ(m.name, "untouched");
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ParseVehicleModelError,
    ::testing::Values(
        BadCase{"unknown key (typo)", "mass_kgg: 1.0\n", "mass_kgg"},
        BadCase{"wrong type", "mass_kg: heavy\n", "mass_kg"},
        BadCase{"wrong type for an int", "rotor_count: four\n", "rotor_count"},
        BadCase{"negative mass", "mass_kg: -0.5\n", "mass_kg"},
        BadCase{"non-finite mass", "mass_kg: .nan\n", "mass_kg"},
        // Hover needs 429 rad/s with the defaults; 450 leaves less than the 10 % margin.
        BadCase{"max speed below hover", "rotor_speed_max_radps: 400\n", "rotor_speed_max_radps"},
        BadCase{"max speed without margin", "rotor_speed_max_radps: 450\n", "rotor_speed_max_radps"},
        // validate() promises "speed limits that can hover": a floor above 429 rad/s always climbs.
        BadCase{"min speed above hover", "rotor_speed_min_radps: 500\n", "rotor_speed_min_radps"},
        BadCase{"min above max", "rotor_speed_min_radps: 950\n", "rotor_speed_min_radps"},
        BadCase{"invalid layout", "layout: h\n", "layout"},
        BadCase{"odd rotor count", "rotor_count: 5\n", "rotor_count"},
        BadCase{"two inertia values", "inertia_kgm2: [0.01, 0.01]\n", "inertia_kgm2"},
        BadCase{"zero inertia", "inertia_kgm2: [0.01, 0.0, 0.02]\n", "inertia_kgm2"},
        BadCase{"not a mapping", "- 1\n- 2\n", "mapping"},
        // A hostile file must get an error, not an exception out of the parser.
        BadCase{"sequence as a key", "? [a, b]\n: 1\n", "key"},
        BadCase{"mapping as a value", "mass_kg: {a: 1}\n", "mass_kg"},
        BadCase{"not YAML", "mass_kg: [1, 2\n", "YAML"}),
    [](const auto& param_info) {
      std::string s = param_info.param.what;
      for (char& ch : s)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return s;
    });

TEST(LoadVehicleModel, MissingFileNamesThePath) {
  fm::VehicleModel m;
  const std::string path = "/nonexistent/flight/models/nope.yaml";
  const std::string err = fm::load_vehicle_model(path, m);
  ASSERT_FALSE(err.empty());
  EXPECT_NE(err.find(path), std::string::npos) << err;
}

// A readable file goes through the same parser, and its errors carry the path too.
TEST(LoadVehicleModel, ReadsFileAndPrefixesErrorsWithPath) {
  const std::string path = ::testing::TempDir() + "flight_model_test_" + std::to_string(::getpid()) + ".yaml";
  {
    std::ofstream f(path);
    f << kGoodModel;
  }
  fm::VehicleModel m;
  EXPECT_EQ(fm::load_vehicle_model(path, m), "");
  EXPECT_EQ(m.name, "test_hex");
  {
    std::ofstream f(path);
    f << "mass_kg: -1\n";
  }
  const std::string err = fm::load_vehicle_model(path, m);
  EXPECT_EQ(err.rfind(path, 0), 0u) << err;
  EXPECT_NE(err.find("mass_kg"), std::string::npos) << err;
  std::remove(path.c_str());
}

}  // namespace
