/* The plugin ABI's structs exactly as version 1.0 defined them (before the 2-DOF helicopter's
 * fields were appended in 1.1), for the test plugin abi_1_0.so, which stands for a plugin built
 * against the 1.0 header, and for the test that checks 1.1 only appended. */
#ifndef FLIGHT_TEST_ABI_1_0_H
#define FLIGHT_TEST_ABI_1_0_H

#include <stddef.h>
#include <stdint.h>

typedef struct abi10_vehicle {
  uint32_t struct_size;
  uint32_t rotor_count;
  double mass_kg;
  double gravity_mps2;
  double arm_length_m;
  double inertia_kgm2[3];
  double k_thrust;
  double k_drag;
  double motor_time_constant_s;
  double rotor_speed_min_radps;
  double rotor_speed_max_radps;
  int32_t layout;
} abi10_vehicle;

typedef struct abi10_input {
  uint32_t struct_size;
  uint32_t flags;
  int64_t stamp_ns;
  double dt_s;
  double position_m[3];
  double velocity_mps[3];
  double attitude_q[4];
  double angular_velocity_radps[3];
  double ref_position_m[3];
  double ref_velocity_mps[3];
  double ref_acceleration_mps2[3];
  double ref_yaw_rad;
} abi10_input;

typedef struct abi10_output {
  uint32_t struct_size;
  uint32_t count;
  double values[8];
} abi10_output;

typedef struct abi10_instance abi10_instance;

typedef struct abi10_entry {
  uint32_t abi_major;
  uint32_t abi_minor;
  uint32_t struct_size;
  const char* name;
  const char* version;
  const char* description;
  int32_t output_kind;
  abi10_instance* (*create)(const abi10_vehicle* vehicle, const char* params_yaml, double period_s, char* error,
                            size_t error_size);
  int32_t (*step)(abi10_instance* self, const abi10_input* in, abi10_output* out);
  int32_t (*handover)(abi10_instance* self, const abi10_input* in, const abi10_output* applied);
  void (*reset)(abi10_instance* self);
  void (*destroy)(abi10_instance* self);
} abi10_entry;

#endif
