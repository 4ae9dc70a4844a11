/* incomplete.so: the right ABI, but the entry table has no step(). */
#include "fault_stubs.h"

FAULT_EXPORT const flight_plugin_entry_t flight_plugin_entry = {
    FLIGHT_PLUGIN_ABI_MAJOR, FLIGHT_PLUGIN_ABI_MINOR, sizeof(flight_plugin_entry_t), "incomplete", "0.0.1",
    "test plugin: step is NULL", FLIGHT_OUTPUT_THRUST_TORQUE,
    stub_create, NULL, stub_handover, stub_reset, stub_destroy,
};
