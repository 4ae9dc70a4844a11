/* no_entry.so: a perfectly good shared library that is not a flightd plugin (it exports a
 * function, but no flight_plugin_entry). */
__attribute__((visibility("default"))) int not_a_flight_plugin(int x) { return x + 1; }
