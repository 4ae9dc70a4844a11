/* flightd controller plugin ABI, version 1.1.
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
 * world. The ABI is C so that a plugin built by another compiler (or in C) loads the same way.
 *
 * History.
 *   1.0  the multirotor ABI.
 *   1.1  the 2-DOF helicopter of seed 002: flight_vehicle gains vehicle_kind and the helicopter's
 *        model (appended after `layout`), flight_plugin_input gains ref_pitch_rad (appended after
 *        ref_yaw_rad). A 1.0 plugin loads unchanged: it reads no field past its own struct sizes.
 *        A plugin that reads an appended field checks the struct_size it is handed first
 *        (FLIGHT_VEHICLE_HAS / FLIGHT_INPUT_HAS below).
 *        Later, without a version change: the optional symbol flight_plugin_params_schema (at the
 *        end of this file), which the host looks up by name; the entry table is unchanged. */
#ifndef FLIGHT_PLUGIN_API_H
#define FLIGHT_PLUGIN_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FLIGHT_PLUGIN_ABI_MAJOR 1
#define FLIGHT_PLUGIN_ABI_MINOR 1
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
  FLIGHT_OUTPUT_MOTOR_VOLTAGE = 3        /* motor voltages [Vp, Vy], V (2-DOF helicopter), clamped by the host */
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
  /* ABI 1.1 (check struct_size before reading these: FLIGHT_VEHICLE_HAS(v, heli_pitch_limits_rad)) */
  int32_t vehicle_kind;         /* flight_vehicle_kind; a 1.0 host sends only multirotors */
  /* The 2-DOF helicopter (vehicle_kind FLIGHT_VEHICLE_HELI2DOF; zero otherwise), seed 002 eq. 1-4
   * and Table I: (Jp + m l^2) pitch'' = Kp1 Vp + Kp2 Vy - Bp pitch' - m g l cos(pitch) - ...,
   * (Jy + m l^2 cos^2 pitch) yaw'' = Ky1 Vp + Ky2 Vy - By yaw' + ...; mass_kg and gravity_mps2
   * above are m and g. Pitch is nose-up about the pivot, yaw about world z. */
  double heli_kp1_nm_per_v;     /* pitch torque per pitch-motor volt */
  double heli_kp2_nm_per_v;     /* pitch torque per yaw-motor volt */
  double heli_ky1_nm_per_v;     /* yaw torque per pitch-motor volt */
  double heli_ky2_nm_per_v;     /* yaw torque per yaw-motor volt */
  double heli_bp_nms;           /* pitch viscous damping */
  double heli_by_nms;           /* yaw viscous damping */
  double heli_jp_kgm2;
  double heli_jy_kgm2;
  double heli_arm_m;            /* l: pivot to centre of mass */
  double heli_voltage_max_v[2]; /* amplifier limits of Vp, Vy: outputs are clamped to +-these */
  double heli_pitch_limits_rad[2];
} flight_vehicle;

typedef enum flight_vehicle_kind {
  FLIGHT_VEHICLE_MULTIROTOR = 0,
  FLIGHT_VEHICLE_HELI2DOF = 1   /* flies FLIGHT_OUTPUT_MOTOR_VOLTAGE controllers only */
} flight_vehicle_kind;

/* Whether a struct handed over by the host carries `field` (appended in a later minor version). */
#define FLIGHT_VEHICLE_HAS(v, field) \
  ((v)->struct_size >= offsetof(flight_vehicle, field) + sizeof(((const flight_vehicle*)0)->field))
#define FLIGHT_INPUT_HAS(in, field) \
  ((in)->struct_size >= offsetof(flight_plugin_input, field) + sizeof(((const flight_plugin_input*)0)->field))
/* The sizes of ABI 1.0's structs: what a 1.0 host hands a plugin. */
#define FLIGHT_VEHICLE_SIZE_1_0 (offsetof(flight_vehicle, layout) + sizeof(int32_t))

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
  /* ABI 1.1: the pitch reference of a 2-DOF helicopter (nose up, rad; 0 for multirotors). Read it
   * only when FLIGHT_INPUT_HAS(in, ref_pitch_rad). The helicopter's yaw reference is ref_yaw_rad. */
  double ref_pitch_rad;
} flight_plugin_input;

#define FLIGHT_INPUT_SIZE_1_0 (offsetof(flight_plugin_input, ref_yaw_rad) + sizeof(double))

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

  /* [rt] Clears internal state. flightd's control thread calls it when the vehicle arms (a cycle's
   * command), so it must keep step()'s rules: no allocation, no locks, bounded time. A plugin may
   * also call its own reset from step() (pid_cascade does, on the ground). */
  void (*reset)(flight_plugin_instance* self);

  /* [non-rt] */
  void (*destroy)(flight_plugin_instance* self);
} flight_plugin_entry_t;

/* Optional: the plugin's params schema, its params.yaml as NUL-terminated YAML text (PX4's params
 * layout: a leaf {description, unit, min, max, default} or {description, values, default}; other
 * maps are groups). flight_add_plugin (plugins/CMakeLists.txt) embeds plugins/<name>/params.yaml
 * and exports it. The host checks the params against it before create(): unknown keys, values of
 * the wrong type and values outside [min, max] are refused with the key named. A plugin without
 * this symbol still loads, but only with empty params: what it would do with unchecked ones
 * (ignore a misspelt key, fly a gain of 1e6) is what the check is there to prevent.
 * [non-rt] The text must stay valid as long as the library is loaded. */
#define FLIGHT_PLUGIN_PARAMS_SCHEMA_SYMBOL "flight_plugin_params_schema"
typedef const char* (*flight_plugin_params_schema_fn)(void);
const char* flight_plugin_params_schema(void);

#ifdef __cplusplus
}
#endif

#endif /* FLIGHT_PLUGIN_API_H */
