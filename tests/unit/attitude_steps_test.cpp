// Pitch/yaw reference files for the 2-DOF helicopter: piecewise-constant steps that hold each
// key until changed, torque pulses, and strict parsing.
#include "flight/mission/attitude_steps.hpp"

#include <gtest/gtest.h>

namespace fmi = flight::mission;

namespace {

TEST(AttitudeSteps, StepsHoldUntilChanged) {
  fmi::AttitudeSteps s;
  ASSERT_EQ(fmi::AttitudeSteps::parse("steps:\n"
                                      "  - {t_s: 0.5, pitch_rad: 0.1}\n"
                                      "  - {t_s: 2, yaw_rad: -0.4}\n"
                                      "  - {t_s: 3, pitch_rad: 0}\n"
                                      "duration_s: 5\n",
                                      s),
            "");
  EXPECT_DOUBLE_EQ(s.at(0.0).pitch_rad, 0.1);  // before the first step: its values
  EXPECT_DOUBLE_EQ(s.at(1.999).yaw_rad, 0.0);
  EXPECT_DOUBLE_EQ(s.at(2.0).yaw_rad, -0.4);   // exactly at t_s: the new value (a step)
  EXPECT_DOUBLE_EQ(s.at(2.5).pitch_rad, 0.1);  // pitch held through the yaw step
  EXPECT_DOUBLE_EQ(s.at(4.0).pitch_rad, 0.0);
  EXPECT_DOUBLE_EQ(s.at(4.0).yaw_rad, -0.4);
  EXPECT_DOUBLE_EQ(s.duration_s(), 5.0);
}

TEST(AttitudeSteps, PulsesAddTorqueOnTheirAxis) {
  fmi::AttitudeSteps s;
  ASSERT_EQ(fmi::AttitudeSteps::parse("steps: [{t_s: 0}]\n"
                                      "disturbance:\n"
                                      "  - {axis: pitch, start_s: 1, duration_s: 0.1, amplitude_nm: 0.3}\n"
                                      "  - {axis: yaw, start_s: 1.05, duration_s: 0.1, amplitude_nm: -0.2}\n",
                                      s),
            "");
  EXPECT_DOUBLE_EQ(s.disturbance(0.99)[0], 0.0);
  EXPECT_DOUBLE_EQ(s.disturbance(1.0)[0], 0.3);
  EXPECT_DOUBLE_EQ(s.disturbance(1.07)[1], -0.2);
  EXPECT_DOUBLE_EQ(s.disturbance(1.1)[0], 0.0);
}

TEST(AttitudeSteps, TheShippedFileLoads) {
  fmi::AttitudeSteps s;
  ASSERT_EQ(fmi::AttitudeSteps::load(FLIGHT_SOURCE_DIR "/deploy/missions/heli2dof_steps.yaml", s), "");
  EXPECT_EQ(s.name(), "heli2dof_steps");
  EXPECT_GT(s.steps().size(), 1u);
}

TEST(AttitudeSteps, BadFilesSayWhy) {
  fmi::AttitudeSteps s;
  struct Case {
    const char* text;
    const char* says;
  };
  for (const Case& c : {Case{"steps: []", "non-empty"}, Case{"steps: [{pitch_rad: 1}]", "t_s is required"},
                        Case{"steps: [{t_s: 1}, {t_s: 1}]", "increase"},
                        Case{"steps: [{t_s: 0, pich_rad: 1}]", "unknown key 'pich_rad'"},
                        Case{"steps: [{t_s: 0, yaw_rad: .nan}]", "finite"},
                        Case{"kind: mission\nsteps: [{t_s: 0}]", "attitude_steps"},
                        Case{"steps: [{t_s: 0}]\ndisturbance: [{axis: roll, start_s: 0, duration_s: 1, amplitude_nm: 1}]",
                             "pitch or yaw"},
                        Case{"steps: [{t_s: 3}]\nduration_s: 1", "before the last step"}}) {
    const std::string err = fmi::AttitudeSteps::parse(c.text, s);
    EXPECT_NE(err.find(c.says), std::string::npos) << c.text << " -> " << err;
  }
}

}  // namespace
