/* heli_volts.so: a motor-voltage plugin for the 2-DOF helicopter tests of flightd's vehicle
 * (tests/faults/heli_core_test.cpp). It outputs fixed voltages, whatever the input, so that the
 * host's clamping, its non-finite handling and its failsafe ramp can be checked exactly.
 *
 * params: {vp: VP, vy: VY, nan_after: N}, in this order and spelling (sscanf reads them): output
 * [VP, VY] V; from step() call N on (N > 0) both are NaN. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "flight/plugin_api.h"

struct flight_plugin_instance {
  double vp, vy;
  long nan_after, calls;
};

static flight_plugin_instance* hv_create(const flight_vehicle* vehicle, const char* params_yaml, double period_s, char* error,
                                         size_t error_size) {
  (void)vehicle;
  (void)period_s;
  flight_plugin_instance* self = (flight_plugin_instance*)calloc(1, sizeof(flight_plugin_instance));
  if (!self) return NULL;
  if (!params_yaml || sscanf(params_yaml, " {vp: %lf, vy: %lf, nan_after: %ld}", &self->vp, &self->vy, &self->nan_after) != 3) {
    snprintf(error, error_size, "params must be {vp: VP, vy: VY, nan_after: N}");
    free(self);
    return NULL;
  }
  return self;
}

static int32_t hv_step(flight_plugin_instance* self, const flight_plugin_input* in, flight_plugin_output* out) {
  (void)in;
  ++self->calls;
  const int bad = self->nan_after > 0 && self->calls >= self->nan_after;
  out->count = 2;
  out->values[0] = bad ? (double)NAN : self->vp;
  out->values[1] = bad ? (double)NAN : self->vy;
  return FLIGHT_PLUGIN_OK;
}

static int32_t hv_handover(flight_plugin_instance* self, const flight_plugin_input* in, const flight_plugin_output* applied) {
  (void)self;
  (void)in;
  (void)applied;
  return FLIGHT_PLUGIN_OK;
}
static void hv_reset(flight_plugin_instance* self) { self->calls = 0; }
static void hv_destroy(flight_plugin_instance* self) { free(self); }

/* Written by hand, as a plugin built without flight_add_plugin would: the host refuses params for
 * a plugin that has no schema. The voltages are unbounded so that the host's clamping is tested. */
__attribute__((visibility("default"))) const char* flight_plugin_params_schema(void) {
  return "vp: {description: pitch motor voltage, unit: V, min: -.inf, max: .inf, default: 0}\n"
         "vy: {description: yaw motor voltage, unit: V, min: -.inf, max: .inf, default: 0}\n"
         "nan_after: {description: the step() call from which both are NaN (0 = never), unit: '', min: 0, max: .inf, default: 0}\n";
}

__attribute__((visibility("default"))) const flight_plugin_entry_t flight_plugin_entry = {
    FLIGHT_PLUGIN_ABI_MAJOR, FLIGHT_PLUGIN_ABI_MINOR, sizeof(flight_plugin_entry_t), "heli_volts", "0.0.1",
    "test plugin: fixed motor voltages, NaN after N calls", FLIGHT_OUTPUT_MOTOR_VOLTAGE,
    hv_create, hv_step, hv_handover, hv_reset, hv_destroy,
};
