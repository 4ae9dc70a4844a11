/* nan_output.so: a plugin that lies. step() returns FLIGHT_PLUGIN_OK but the outputs are NaN.
 * Output kind: rotor speeds (rad/s), which the host clamps to the rotor range itself.
 *
 * params:
 *   (empty)             count = 4, every value NaN
 *   "short_count: true" count = 1 with a finite values[0], NaN in values[1..] (the host must not
 *                       read past count, or must refuse a count that does not cover the rotors) */
#include <math.h>
#include <string.h>

#include "fault_stubs.h"

static flight_plugin_instance* nan_create(const flight_vehicle* vehicle, const char* params_yaml, double period_s,
                                          char* error, size_t error_size) {
  flight_plugin_instance* self = stub_create(vehicle, params_yaml, period_s, error, error_size);
  if (self && params_yaml && strstr(params_yaml, "short_count: true")) self->short_count = 1;
  return self;
}

/* The host refuses params for a plugin without a schema (plugin_api.h). */
__attribute__((visibility("default"))) const char* flight_plugin_params_schema(void) {
  return "short_count: {description: report one finite value instead of four NaNs, values: [false, true], default: false}\n";
}

static int32_t nan_step(flight_plugin_instance* self, const flight_plugin_input* in, flight_plugin_output* out) {
  (void)in;
  for (unsigned i = 0; i < FLIGHT_PLUGIN_MAX_OUTPUTS; ++i) out->values[i] = (double)NAN;
  if (self->short_count) {
    out->count = 1;
    out->values[0] = 400.0;
  } else {
    out->count = 4;
  }
  return FLIGHT_PLUGIN_OK;
}

FAULT_EXPORT const flight_plugin_entry_t flight_plugin_entry = {
    FLIGHT_PLUGIN_ABI_MAJOR, FLIGHT_PLUGIN_ABI_MINOR, sizeof(flight_plugin_entry_t), "nan_output", "0.0.1",
    "test plugin: step() says OK and writes NaN", FLIGHT_OUTPUT_ROTOR_SPEED,
    nan_create, nan_step, stub_handover, stub_reset, stub_destroy,
};
