/* create_fails.so: create() refuses the design and says why. */
#include "fault_stubs.h"

static flight_plugin_instance* failing_create(const flight_vehicle* vehicle, const char* params_yaml,
                                              double period_s, char* error, size_t error_size) {
  (void)vehicle;
  (void)params_yaml;
  (void)period_s;
  if (error && error_size > 0) snprintf(error, error_size, "%s", "gain matrix is singular");
  return NULL;
}

FAULT_EXPORT const flight_plugin_entry_t flight_plugin_entry = {
    FLIGHT_PLUGIN_ABI_MAJOR, FLIGHT_PLUGIN_ABI_MINOR, sizeof(flight_plugin_entry_t), "create_fails", "0.0.1",
    "test plugin: create() returns NULL", FLIGHT_OUTPUT_THRUST_TORQUE,
    failing_create, stub_step, stub_handover, stub_reset, stub_destroy,
};
