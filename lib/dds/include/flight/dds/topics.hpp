#pragma once
// Topic names (STYLE.md), one place for every process.
namespace flight::dds::topic {
inline constexpr const char* imu_sample = "flight/imu_sample";
inline constexpr const char* mocap_pose = "flight/mocap_pose";
inline constexpr const char* state_estimate = "flight/state_estimate";
inline constexpr const char* setpoint = "flight/setpoint";
inline constexpr const char* plant_truth = "flight/plant_truth";
inline constexpr const char* actuator_command = "flight/actuator_command";
inline constexpr const char* motor_feedback = "flight/motor_feedback";
inline constexpr const char* control_request = "flight/control_request";
inline constexpr const char* control_reply = "flight/control_reply";
inline constexpr const char* controller_status = "flight/controller_status";
inline constexpr const char* ground_setpoint = "flight/ground_setpoint";
}  // namespace flight::dds::topic
