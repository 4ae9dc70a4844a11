/* Shared pieces of the hostile test plugins: a do-nothing instance and the table functions that
 * behave, so that each plugin differs from a good one in exactly the way its name says. */
#ifndef FLIGHT_FAULT_STUBS_H
#define FLIGHT_FAULT_STUBS_H

#include <stdio.h>
#include <stdlib.h>

#include "flight/plugin_api.h"

struct flight_plugin_instance {
  int short_count; /* nan_output: declare 1 value and leave NaN in the others */
};

static inline flight_plugin_instance* stub_create(const flight_vehicle* vehicle, const char* params_yaml,
                                                  double period_s, char* error, size_t error_size) {
  (void)vehicle;
  (void)params_yaml;
  (void)period_s;
  (void)error;
  (void)error_size;
  return (flight_plugin_instance*)calloc(1, sizeof(flight_plugin_instance));
}

static inline int32_t stub_step(flight_plugin_instance* self, const flight_plugin_input* in, flight_plugin_output* out) {
  (void)self;
  (void)in;
  out->count = 4;
  for (unsigned i = 0; i < 4; ++i) out->values[i] = 0.0;
  return FLIGHT_PLUGIN_OK;
}

static inline int32_t stub_handover(flight_plugin_instance* self, const flight_plugin_input* in,
                                    const flight_plugin_output* applied) {
  (void)self;
  (void)in;
  (void)applied;
  return FLIGHT_PLUGIN_OK;
}

static inline void stub_reset(flight_plugin_instance* self) { (void)self; }

static inline void stub_destroy(flight_plugin_instance* self) { free(self); }

#define FAULT_EXPORT __attribute__((visibility("default")))

#endif /* FLIGHT_FAULT_STUBS_H */
