// Mission: parsing every item type, the reference inside each phase, errors, and the shipped
// deploy/missions/default.yaml.
#include "flight/mission/mission.hpp"

#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <string>
#include <gtest/gtest.h>

namespace fmi = flight::mission;

namespace {

// The example of mission.hpp. Start times: takeoff 0, hover 5, goto 15, waypoints 23 (3 x 5 s by
// default), land 38; total 46 s.
constexpr const char* kAllItems = R"(
name: all_items
items:
  - {type: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 5}
  - {type: hover, duration_s: 10, yaw_rad: 0.5}
  - {type: goto, name: step, position_m: [1, 0, 1], duration_s: 8}
  - {type: waypoints, name: square, points: [[1,1,1],[0,1,1],[0,0,1]], segment_s: 5}
  - {type: land, descent_mps: 0.4, duration_s: 8}
)";

constexpr std::array<double, 3> kOrigin{0.0, 0.0, 0.0};

class MissionAllItems : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(fmi::Mission::parse(kAllItems, m), ""); }
  [[nodiscard]] fmi::Reference at(double t, const std::array<double, 3>& origin = kOrigin) const {
    return m.reference(t, origin);
  }
  fmi::Mission m;
};

void expect_position(const fmi::Reference& r, double x, double y, double z) {
  EXPECT_NEAR(r.position_m[0], x, 1e-12);
  EXPECT_NEAR(r.position_m[1], y, 1e-12);
  EXPECT_NEAR(r.position_m[2], z, 1e-12);
}

TEST_F(MissionAllItems, ParsesItemsAndTimeline) {
  EXPECT_EQ(m.name(), "all_items");
  ASSERT_EQ(m.items().size(), 5u);
  const fmi::ItemType types[] = {fmi::ItemType::takeoff, fmi::ItemType::hover, fmi::ItemType::go_to,
                                 fmi::ItemType::waypoints, fmi::ItemType::land};
  const double starts[] = {0, 5, 15, 23, 38};
  const char* names[] = {"takeoff", "hover", "step", "square", "land"};  // default name: the type
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(m.items()[i].type, types[i]) << i;
    EXPECT_DOUBLE_EQ(m.items()[i].start_s, starts[i]) << i;
    EXPECT_EQ(m.items()[i].name, names[i]) << i;
  }
  EXPECT_DOUBLE_EQ(m.items()[3].duration_s, 15.0);  // waypoints default: segment_s x points
  ASSERT_EQ(m.items()[3].points.size(), 3u);
  EXPECT_DOUBLE_EQ(m.items()[3].points[1][1], 1.0);
  EXPECT_DOUBLE_EQ(m.items()[1].yaw_rad, 0.5);
  EXPECT_DOUBLE_EQ(m.duration_s(), 46.0);
}

// Takeoff is a ramp at climb_mps (velocity feed-forward too), then holds the altitude.
TEST_F(MissionAllItems, TakeoffRampsThenHolds) {
  auto r = at(1.0);
  EXPECT_EQ(r.phase, 0);
  expect_position(r, 0, 0, 0.5);
  EXPECT_DOUBLE_EQ(r.velocity_mps[2], 0.5);
  EXPECT_FALSE(r.landing);
  r = at(1.9);
  EXPECT_NEAR(r.position_m[2], 0.95, 1e-12);
  r = at(3.0);  // 1.0 m reached at 2 s
  EXPECT_EQ(r.phase, 0);
  expect_position(r, 0, 0, 1.0);
  EXPECT_EQ(r.velocity_mps[2], 0.0);
}

// Takeoff climbs above the start point; goto and waypoints are absolute.
TEST_F(MissionAllItems, TakeoffIsRelativeToOrigin) {
  const std::array<double, 3> origin{2.0, -3.0, 0.5};
  expect_position(at(1.0, origin), 2.0, -3.0, 1.0);
  expect_position(at(4.0, origin), 2.0, -3.0, 1.5);
  expect_position(at(10.0, origin), 2.0, -3.0, 1.5);  // hover holds where takeoff ended
  expect_position(at(16.0, origin), 1.0, 0.0, 1.0);
}

TEST_F(MissionAllItems, HoverHoldsWithItsYaw) {
  const auto r = at(7.0);
  EXPECT_EQ(r.phase, 1);
  expect_position(r, 0, 0, 1.0);
  EXPECT_DOUBLE_EQ(r.yaw_rad, 0.5);
  for (double v : r.velocity_mps) EXPECT_EQ(v, 0.0);
}

// goto is a step: the whole reference jumps at the item's start (the test signal of the papers).
TEST_F(MissionAllItems, GotoIsAStep) {
  expect_position(at(14.999), 0, 0, 1.0);
  auto r = at(15.0);
  EXPECT_EQ(r.phase, 2);
  expect_position(r, 1, 0, 1);
  r = at(22.9);
  expect_position(r, 1, 0, 1);
  for (double v : r.velocity_mps) EXPECT_EQ(v, 0.0);
}

TEST_F(MissionAllItems, WaypointsHoldEachPointForSegment) {
  expect_position(at(23.0), 1, 1, 1);
  expect_position(at(27.9), 1, 1, 1);
  expect_position(at(28.0), 0, 1, 1);
  expect_position(at(33.5), 0, 0, 1);
  EXPECT_EQ(at(37.9).phase, 3);
  expect_position(at(37.9), 0, 0, 1);
}

// Land descends at descent_mps from where the last item left the reference, then holds at (or
// below) the start height so that the vehicle really touches down; landing is flagged throughout.
TEST_F(MissionAllItems, LandDescends) {
  auto r = at(39.0);
  EXPECT_EQ(r.phase, 4);
  EXPECT_TRUE(r.landing);
  expect_position(r, 0, 0, 1.0 - 0.4);
  EXPECT_DOUBLE_EQ(r.velocity_mps[2], -0.4);
  r = at(45.9);
  EXPECT_TRUE(r.landing);
  EXPECT_LE(r.position_m[2], kOrigin[2]);
  EXPECT_GT(r.position_m[2], kOrigin[2] - 1.0);
  EXPECT_EQ(r.velocity_mps[2], 0.0);
}

TEST_F(MissionAllItems, FinishedAfterDuration) {
  EXPECT_FALSE(at(45.99).finished);
  const auto r = at(46.0);
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.phase, -1);
  EXPECT_TRUE(r.landing);  // the mission ended with a land: stay disarmed
  EXPECT_LE(r.position_m[2], 0.0);
  EXPECT_TRUE(at(1000.0).finished);
}

// Without duration_s, takeoff lasts the climb plus 2 s and land 10 s.
TEST(Mission, DefaultDurations) {
  fmi::Mission m;
  ASSERT_EQ(fmi::Mission::parse("items:\n  - {type: takeoff, altitude_m: 2.0, climb_mps: 1.0}\n"
                                "  - {type: land}\n",
                                m),
            "");
  EXPECT_EQ(m.name(), "mission");
  EXPECT_DOUBLE_EQ(m.items()[0].duration_s, 4.0);
  EXPECT_DOUBLE_EQ(m.items()[1].duration_s, 10.0);
  EXPECT_DOUBLE_EQ(m.duration_s(), 14.0);
}

struct BadMission {
  const char* what;
  const char* yaml;
  const char* must_mention;
};

void PrintTo(const BadMission& c, std::ostream* os) { *os << c.what; }


class MissionError : public ::testing::TestWithParam<BadMission> {};

TEST_P(MissionError, IsRejectedWithAReason) {
  const BadMission& c = GetParam();
  fmi::Mission m;
  ASSERT_EQ(fmi::Mission::parse("name: keep\nitems: [{type: hover, duration_s: 1}]\n", m), "");
  const std::string err = fmi::Mission::parse(c.yaml, m);
  ASSERT_FALSE(err.empty()) << c.what;
  EXPECT_NE(err.find(c.must_mention), std::string::npos) << c.what << ": '" << err << "'";
  EXPECT_EQ(m.name(), "keep");  // a rejected file leaves the previous mission alone
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MissionError,
    ::testing::Values(
        BadMission{"unknown type", "items: [{type: loiter, duration_s: 3}]", "loiter"},
        BadMission{"missing type", "items: [{duration_s: 3}]", "type"},
        BadMission{"unknown key", "items: [{type: hover, duration: 3}]", "duration"},
        BadMission{"goto without position", "items: [{type: goto, duration_s: 3}]", "position_m"},
        BadMission{"waypoints without points", "items: [{type: waypoints}]", "points"},
        BadMission{"position of two values", "items: [{type: goto, position_m: [1, 2], duration_s: 3}]",
                   "position_m"},
        BadMission{"NaN position", "items: [{type: goto, position_m: [.nan, 0, 1], duration_s: 3}]",
                   "position_m"},
        BadMission{"infinite point", "items: [{type: waypoints, points: [[0, 0, 1], [1, .inf, 1]]}]", "points"},
        BadMission{"infinite duration", "items: [{type: hover, duration_s: .inf}]", "duration_s"},
        BadMission{"NaN duration", "items: [{type: hover, duration_s: .nan}]", "duration_s"},
        BadMission{"negative duration", "items: [{type: hover, duration_s: -1}]", "duration_s"},
        BadMission{"NaN climb rate", "items: [{type: takeoff, climb_mps: .nan}]", "climb_mps"},
        BadMission{"infinite yaw", "items: [{type: hover, duration_s: 1, yaw_rad: -.inf}]", "yaw_rad"},
        BadMission{"NaN altitude", "items: [{type: takeoff, altitude_m: .nan}]", "altitude_m"},
        BadMission{"wrong type for a number", "items: [{type: hover, duration_s: long}]", "mission"},
        BadMission{"error names the item", "items: [{type: hover, duration_s: 1}, {type: goto}]", "item 2"},
        BadMission{"no items", "name: empty\nitems: []", "items"},
        BadMission{"not a mapping", "- 1", "items"},
        BadMission{"not YAML", "items: [{type: hover", "mission"}),
    [](const auto& param_info) {
      std::string s = param_info.param.what;
      for (char& ch : s)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return s;
    });

TEST(Mission, LoadMissingFileNamesThePath) {
  fmi::Mission m;
  const std::string path = "/nonexistent/missions/none.yaml";
  const std::string err = fmi::Mission::load(path, m);
  EXPECT_NE(err.find(path), std::string::npos) << err;
}

// The mission that flight-sitl flies by default must load and give a finite reference throughout.
TEST(Mission, DeployedDefaultMissionLoads) {
  const std::filesystem::path path = std::filesystem::path(FLIGHT_SOURCE_DIR) / "deploy/missions/default.yaml";
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  fmi::Mission m;
  ASSERT_EQ(fmi::Mission::load(path.string(), m), "");
  ASSERT_FALSE(m.items().empty());
  ASSERT_GT(m.duration_s(), 0.0);
  EXPECT_EQ(m.reference(0.0, kOrigin).phase, 0);
  for (double t = 0.0; t < m.duration_s(); t += 0.05) {
    const auto r = m.reference(t, kOrigin);
    ASSERT_GE(r.phase, 0) << "t " << t;
    ASSERT_FALSE(r.finished) << "t " << t;
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(std::isfinite(r.position_m[static_cast<size_t>(k)])) << "t " << t;
      ASSERT_TRUE(std::isfinite(r.velocity_mps[static_cast<size_t>(k)])) << "t " << t;
    }
  }
  EXPECT_TRUE(m.reference(m.duration_s(), kOrigin).finished);
}


// A circle starts and ends at rest where the vehicle was, keeps its radius, and its velocity and
// acceleration are the derivatives of its position (the controllers' feed-forward relies on it).
TEST(Mission, CircleIsSmoothAndClosed) {
  fmi::Mission m;
  ASSERT_EQ(fmi::Mission::parse("items:\n"
                                "  - {type: goto, position_m: [1, 2, 1], duration_s: 1}\n"
                                "  - {type: circle, radius_m: 0.5, period_s: 4, laps: 2, swap: lqr}\n",
                                m),
            "");
  ASSERT_EQ(m.items().size(), 2u);
  EXPECT_EQ(m.items()[1].swap, "lqr");
  EXPECT_DOUBLE_EQ(m.items()[1].duration_s, 12.0);
  const double t0 = m.items()[1].start_s, h = 1e-4;
  const auto start = m.reference(t0, kOrigin);
  EXPECT_NEAR(start.position_m[0], 1.0, 1e-9);
  EXPECT_NEAR(start.position_m[1], 2.0, 1e-9);
  EXPECT_NEAR(std::hypot(start.velocity_mps[0], start.velocity_mps[1]), 0.0, 1e-9);
  double max_speed = 0;
  for (double t = t0 + 0.01; t < t0 + 11.99; t += 0.37) {
    const auto a = m.reference(t - h, kOrigin), b = m.reference(t, kOrigin), c = m.reference(t + h, kOrigin);
    ASSERT_EQ(b.phase, 1);
    EXPECT_NEAR(std::hypot(b.position_m[0] - 0.5, b.position_m[1] - 2.0), 0.5, 1e-9) << "t " << t;
    EXPECT_DOUBLE_EQ(b.position_m[2], 1.0);
    for (size_t k = 0; k < 2; ++k) {
      EXPECT_NEAR(b.velocity_mps[k], (c.position_m[k] - a.position_m[k]) / (2 * h), 1e-5) << "t " << t;
      EXPECT_NEAR(b.acceleration_mps2[k], (c.velocity_mps[k] - a.velocity_mps[k]) / (2 * h), 1e-4) << "t " << t;
    }
    max_speed = std::max(max_speed, std::hypot(b.velocity_mps[0], b.velocity_mps[1]));
  }
  EXPECT_NEAR(max_speed, 2 * M_PI * 0.5 / 4.0, 1e-6);
  const auto end = m.reference(t0 + 12.0 - 1e-9, kOrigin);
  EXPECT_NEAR(end.position_m[0], 1.0, 1e-6);
  EXPECT_NEAR(end.position_m[1], 2.0, 1e-6);
  EXPECT_NEAR(std::hypot(end.velocity_mps[0], end.velocity_mps[1]), 0.0, 1e-6);
}

TEST(Mission, BadCircleAndSwapAreRefused) {
  fmi::Mission m;
  EXPECT_NE(fmi::Mission::parse("items: [{type: circle, radius_m: -1}]", m).find("radius_m"), std::string::npos);
  EXPECT_NE(fmi::Mission::parse("items: [{type: circle, laps: 0}]", m).find("laps"), std::string::npos);
  EXPECT_NE(fmi::Mission::parse("items: [{type: hover, swap: ''}]", m).find("swap"), std::string::npos);
}

}  // namespace
