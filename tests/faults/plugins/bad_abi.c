/* bad_abi.so: a plugin built against a future ABI (major 99). The host must refuse it after
 * reading the first three fields and before calling anything in it. */
#include "fault_stubs.h"

FAULT_EXPORT const flight_plugin_entry_t flight_plugin_entry = {
    99, 0, sizeof(flight_plugin_entry_t), "bad_abi", "0.0.1", "test plugin: ABI 99",
    FLIGHT_OUTPUT_THRUST_TORQUE, stub_create, stub_step, stub_handover, stub_reset, stub_destroy,
};
