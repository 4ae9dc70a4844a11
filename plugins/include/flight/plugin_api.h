/* flightd controller plugin ABI, version 1.0.
 *
 * A plugin is a shared library that exports one const object, `flight_plugin_entry`, whose first
 * three fields are abi_major, abi_minor and struct_size. The host reads those first and refuses
 * the plugin unless abi_major equals its own and struct_size covers every field it will read
 * (fields are only ever appended; a minor bump adds fields at the end).
 *
 * Threads and states, after CLAP:
 *   [non-rt]  called from flightd's manager thread (or the vetting process); may allocate, may
 *             take milliseconds.
 *   [rt]      called from the real-time loop: no allocation, no locks, no system calls, bounded
 *             time. Report failure through the return code, never by blocking or exiting.
 *
 * All numbers are SI. Frames: world ENU (z up), body FLU. Quaternions are (w, x, y, z), body to
 * world. The ABI is C so that a plugin built by another compiler (or in C) loads the same way. */
#ifndef FLIGHT_PLUGIN_API_H
#define FLIGHT_PLUGIN_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FLIGHT_PLUGIN_ABI_MAJOR 1
#define FLIGHT_PLUGIN_ABI_MINOR 0
#define FLIGHT_PLUGIN_ENTRY_SYMBOL "flight_plugin_entry"
#define FLIGHT_PLUGIN_MAX_OUTPUTS 8

/* Result codes, carried as int32_t. */
#define FLIGHT_PLUGIN_OK 0
#define FLIGHT_PLUGIN_ERROR 1       /* the output must not be used */
#define FLIGHT_PLUGIN_SATURATED 2   /* output usable but clipped by the plugin's own limits */

/* What the output vector means. */
typedef enum flight_output_kind {
  FLIGHT_OUTPUT_ROTOR_SPEED = 0,         /* rotor speeds, rad/s, one per rotor */
  FLIGHT_OUTPUT_ROTOR_SPEED_SQUARED = 1, /* rotor speeds squared, rad^2/s^2 */
  FLIGHT_OUTPUT_THRUST_TORQUE = 2,       /* [collective thrust N, torque x, y, z N m], mixed by the host */
  FLIGHT_OUTPUT_MOTOR_VOLTAGE = 3        /* motor voltages, V (2-DOF helicopter) */
} flight_output_kind;

/* The vehicle model the plugin designs its gains from (a file in deploy/models). */
typedef struct flight_vehicle {
  uint32_t struct_size;
  uint32_t rotor_count;
  double mass_kg;
  double gravity_mps2;
  double arm_length_m;
  double inertia_kgm2[3];       /* principal, body x, y, z */
  double k_thrust;              /* N s^2 / rad^2 */
  double k_drag;                /* N m s^2 / rad^2 */
  double motor_time_constant_s;
  double rotor_speed_min_radps;
  double rotor_speed_max_radps;
  int32_t layout;               /* 0: plus, 1: x */
} flight_vehicle;

/* Estimated state and reference for one cycle. */
typedef struct flight_plugin_input {
  uint32_t struct_size;
  uint32_t flags;                 /* FLIGHT_INPUT_* */
  int64_t stamp_ns;               /* time of this cycle */
  double dt_s;                    /* since the previous step() call, clamped by the host */
  double position_m[3];
  double velocity_mps[3];
  double attitude_q[4];
  double angular_velocity_radps[3];
  double ref_position_m[3];
  double ref_velocity_mps[3];
  double ref_acceleration_mps2[3];
  double ref_yaw_rad;
} flight_plugin_input;

#define FLIGHT_INPUT_ARMED 1u
#define FLIGHT_INPUT_ON_GROUND 2u   /* integrators should not wind up */

typedef struct flight_plugin_output {
  uint32_t struct_size;
  uint32_t count;                 /* values in use */
  double values[FLIGHT_PLUGIN_MAX_OUTPUTS];
} flight_plugin_output;

/* Opaque to the host (LV2_Handle style). */
typedef struct flight_plugin_instance flight_plugin_instance;

typedef struct flight_plugin_entry_t {
  uint32_t abi_major;
  uint32_t abi_minor;
  uint32_t struct_size;           /* sizeof(flight_plugin_entry_t) as the plugin was built */
  const char* name;               /* e.g. "pid_cascade" */
  const char* version;
  const char* description;        /* one line, cites the paper */
  int32_t output_kind;            /* flight_output_kind */

  /* [non-rt] Designs the controller for `vehicle` at loop period `period_s` from params given as
   * a YAML document (may be empty). Returns NULL and writes a NUL-terminated reason into `error`
   * (at most error_size bytes) when the params or the model are unusable. */
  flight_plugin_instance* (*create)(const flight_vehicle* vehicle, const char* params_yaml,
                                    double period_s, char* error, size_t error_size);

  /* [rt] One control cycle. */
  int32_t (*step)(flight_plugin_instance* self, const flight_plugin_input* in, flight_plugin_output* out);

  /* [rt, once at a switch] Bumpless transfer: set internal state (integrators, observers, filters)
   * so that the next step() with `in` returns `applied`, the output currently in force. Called on
   * the RT thread in the cycle of the switch (and when a shadow run starts), directly before that
   * step(), so that `in` is the input of that very cycle: the same rules as step() apply. flightd
   * vets it out of process first and fades out whatever difference it leaves. */
  int32_t (*handover)(flight_plugin_instance* self, const flight_plugin_input* in,
                      const flight_plugin_output* applied);

  /* [non-rt] Clears internal state (on arming). */
  void (*reset)(flight_plugin_instance* self);

  /* [non-rt] */
  void (*destroy)(flight_plugin_instance* self);
} flight_plugin_entry_t;

#ifdef __cplusplus
}
#endif

#endif /* FLIGHT_PLUGIN_API_H */
