// The MCAP path of flight-fit: a synthetic flight written with the recorder's topics and types
// reads back sample for sample, and the diagnosis of the file names the effect.
#include "mcap_source.hpp"

#include <filesystem>

#include <gtest/gtest.h>
#include <unistd.h>

#include "diagnose.hpp"
#include "synthetic_flight.hpp"

namespace fm = flight::model;
namespace mf = flight::modelfit;

TEST(McapSource, RoundTripAndDiagnosis) {
  fm::VehicleModel truth;
  truth.effects.thrust_scale = {true, 0.88};
  mf::test::SyntheticOptions so;
  so.duration_s = 30.0;
  const auto log = mf::test::synthetic_flight(truth, so);
  const auto path = (std::filesystem::temp_directory_path() / ("flight-fit-" + std::to_string(getpid()) + ".mcap")).string();
  ASSERT_EQ(mf::write_mcap(log, path), "");
  mf::FlightLog back;
  ASSERT_EQ(mf::load_mcap(path, {}, back), "");
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), log.size());
  ASSERT_TRUE(back.has_speed());
  for (size_t k = 0; k < log.size(); k += 97) {
    EXPECT_NEAR(back.t[k], log.t[k], 1e-9);
    EXPECT_EQ((back.position[k] - log.position[k]).norm(), 0.0);
    EXPECT_EQ(back.command[k][2], log.command[k][2]);
    EXPECT_EQ(back.speed[k][1], log.speed[k][1]);
    EXPECT_EQ(back.airborne[k], log.airborne[k]);
  }
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(back, fm::VehicleModel{}, {}, d), "");
  ASSERT_EQ(d.effects.size(), 1u);
  EXPECT_EQ(d.effects[0].name, "thrust_scale");
  EXPECT_NEAR(d.effects[0].params.at("scale"), 0.88, 0.15 * 0.88);
}
