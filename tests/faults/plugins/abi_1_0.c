/* abi_1_0.so: a plugin built against ABI 1.0 (abi_1_0.h, not today's plugin_api.h): it declares
 * abi_minor 0 and the 1.0 entry size, and reads only 1.0's fields. A 1.1 host must load it and
 * fly it unchanged. step() outputs hover thrust (m g) and level torques, and refuses (ERROR) an
 * input or vehicle smaller than 1.0's, which a host that shrank a struct would hand it. */
#include <stdlib.h>

#include "abi_1_0.h"

struct abi10_instance {
  double hover_n;
};

static abi10_instance* a_create(const abi10_vehicle* v, const char* params_yaml, double period_s, char* error,
                                size_t error_size) {
  (void)params_yaml;
  (void)period_s;
  (void)error;
  (void)error_size;
  if (!v || v->struct_size < sizeof(abi10_vehicle)) return NULL;
  abi10_instance* self = (abi10_instance*)calloc(1, sizeof(abi10_instance));
  if (self) self->hover_n = v->mass_kg * v->gravity_mps2;
  return self;
}

static int32_t a_step(abi10_instance* self, const abi10_input* in, abi10_output* out) {
  if (in->struct_size < sizeof(abi10_input)) return 1;
  out->count = 4;
  out->values[0] = self->hover_n;
  out->values[1] = out->values[2] = out->values[3] = 0.0;
  return 0;
}

static int32_t a_handover(abi10_instance* self, const abi10_input* in, const abi10_output* applied) {
  (void)self;
  (void)in;
  (void)applied;
  return 0;
}
static void a_reset(abi10_instance* self) { (void)self; }
static void a_destroy(abi10_instance* self) { free(self); }

__attribute__((visibility("default"))) const abi10_entry flight_plugin_entry = {
    1, 0, sizeof(abi10_entry), "abi_1_0", "1.0.0", "test plugin built against ABI 1.0: hover thrust",
    2 /* FLIGHT_OUTPUT_THRUST_TORQUE */, a_create, a_step, a_handover, a_reset, a_destroy,
};
