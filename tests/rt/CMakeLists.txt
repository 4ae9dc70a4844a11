# Real-time properties of the control cycle.
flight_add_test(cycle_no_alloc_test LABEL unit SOURCES cycle_no_alloc_test.cpp LIBS flight_daemon_core flight::mission)
target_compile_definitions(cycle_no_alloc_test PRIVATE FLIGHT_PLUGIN_BUILD_DIR="${FLIGHT_PLUGIN_BUILD_DIR}")
add_dependencies(cycle_no_alloc_test flight_plugin_pid_cascade)
