/* Hostile controllers for the hot-swap tests. Each wraps the real pid_cascade (so that it flies
 * well until it does not) and misbehaves in the one way FAULT_MODE names:
 *   SEGV_CREATE   create() dereferences NULL
 *   SEGV_STEP     step() number 101 dereferences NULL
 *   HANG          step() number 50 never returns
 *   NAN_LATER     step() returns NaN from 2 s after its first call (passes vetting and shadow)
 *   DRIFT         steers toward a reference that slides away at 0.3 m/s: the vehicle leaves slowly
 *   ALLOC_BOMB    every step() allocates and touches 64 MiB, and never frees it
 *   HUGE_INITIAL  every step() asks 1e12 N of thrust and 1e12 N m on roll (finite, absurd)
 *   HUGE_LATER    the same from step() number 401 on (passes vetting and a swap's shadow run)
 *   SLOW          step() sleeps 50 ms from step() number 201 on
 *   EXIT_STEP     step() number 101 calls exit(0)
 *   EXIT_CREATE   create() calls exit(0)
 *   CLIMB         steers toward a reference 0.5 m/s higher every second: a fly-away upward
 *   GROUNDED      asks for no thrust at all: the vehicle never leaves the ground
 *   SEGV_HOVER    step() number 3001 dereferences NULL (6 s in: hovering)
 *   EXIT_HOVER    step() number 3001 calls _exit(0): no handler runs, flightd ends with status 0
 * FAULT_INNER_PLUGIN is the path of pid_cascade.so (a compile definition). */
#include <dlfcn.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "flight/plugin_api.h"

#define SEGV_CREATE 1
#define SEGV_STEP 2
#define HANG 3
#define NAN_LATER 4
#define DRIFT 5
#define ALLOC_BOMB 6
#define HUGE_INITIAL 7
#define HUGE_LATER 8
#define SLOW 9
#define EXIT_STEP 10
#define EXIT_CREATE 11
#define CLIMB 12
#define GROUNDED 13
#define SEGV_HOVER 14
#define EXIT_HOVER 15

struct flight_plugin_instance {
  void* lib;
  const flight_plugin_entry_t* inner;
  flight_plugin_instance* self;
  long calls;
  int64_t first_stamp_ns;
};

static void crash(void) {
  volatile int* volatile p = NULL;
  *p = 1;
}

static flight_plugin_instance* w_create(const flight_vehicle* vehicle, const char* params_yaml, double period_s,
                                        char* error, size_t error_size) {
  if (FAULT_MODE == SEGV_CREATE) crash();
  if (FAULT_MODE == EXIT_CREATE) exit(0);
  flight_plugin_instance* w = (flight_plugin_instance*)calloc(1, sizeof(*w));
  if (!w) return NULL;
  w->lib = dlopen(FAULT_INNER_PLUGIN, RTLD_NOW | RTLD_LOCAL);
  w->inner = w->lib ? (const flight_plugin_entry_t*)dlsym(w->lib, FLIGHT_PLUGIN_ENTRY_SYMBOL) : NULL;
  if (!w->inner) {
    snprintf(error, error_size, "cannot load the wrapped controller %s", FAULT_INNER_PLUGIN);
    if (w->lib) dlclose(w->lib);
    free(w);
    return NULL;
  }
  w->self = w->inner->create(vehicle, params_yaml, period_s, error, error_size);
  if (!w->self) {
    dlclose(w->lib);
    free(w);
    return NULL;
  }
  return w;
}

static int32_t w_step(flight_plugin_instance* w, const flight_plugin_input* in, flight_plugin_output* out) {
  ++w->calls;
  if (w->calls == 1) w->first_stamp_ns = in->stamp_ns;
  const double t = (double)(in->stamp_ns - w->first_stamp_ns) * 1e-9;
  if (FAULT_MODE == SEGV_STEP && w->calls == 101) crash();
  if (FAULT_MODE == SEGV_HOVER && w->calls == 3001) crash();
  if (FAULT_MODE == EXIT_STEP && w->calls == 101) exit(0);
  if (FAULT_MODE == EXIT_HOVER && w->calls == 3001) _exit(0);
  if (FAULT_MODE == SLOW && w->calls > 200) {
    const struct timespec nap = {0, 50 * 1000 * 1000};
    nanosleep(&nap, NULL);
  }
  if (FAULT_MODE == HANG && w->calls == 50)
    for (;;) {
    }
  if (FAULT_MODE == ALLOC_BOMB) {
    char* p = (char*)malloc(64u << 20);
    if (!p) crash();
    memset(p, 1, 64u << 20);
  }
  flight_plugin_input moved = *in;
  if (FAULT_MODE == DRIFT) moved.ref_position_m[0] += 0.3 * t;
  if (FAULT_MODE == CLIMB) moved.ref_position_m[2] += 0.5 * t;
  const int32_t rc = w->inner->step(w->self, &moved, out);
  if (FAULT_MODE == GROUNDED)
    for (uint32_t i = 0; i < out->count; ++i) out->values[i] = 0.0;
  if (FAULT_MODE == HUGE_INITIAL || (FAULT_MODE == HUGE_LATER && w->calls > 400)) {
    out->values[0] = 1e12;
    out->values[1] = 1e12;
  }
  if (FAULT_MODE == NAN_LATER && t > 2.0)
    for (uint32_t i = 0; i < out->count; ++i) out->values[i] = (double)NAN;
  return rc;
}

static int32_t w_handover(flight_plugin_instance* w, const flight_plugin_input* in, const flight_plugin_output* applied) {
  return w->inner->handover(w->self, in, applied);
}

static void w_reset(flight_plugin_instance* w) { w->inner->reset(w->self); }

static void w_destroy(flight_plugin_instance* w) {
  w->inner->destroy(w->self);
  dlclose(w->lib);
  free(w);
}

__attribute__((visibility("default"))) const flight_plugin_entry_t flight_plugin_entry = {
    FLIGHT_PLUGIN_ABI_MAJOR, FLIGHT_PLUGIN_ABI_MINOR, sizeof(flight_plugin_entry_t), FAULT_NAME, "0.0.1",
    "test plugin: pid_cascade that misbehaves on purpose", FLIGHT_OUTPUT_THRUST_TORQUE,
    w_create, w_step, w_handover, w_reset, w_destroy,
};
