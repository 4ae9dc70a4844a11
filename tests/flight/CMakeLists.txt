# Whole-stack flights through flight-sitl (several processes): label integration, and faults for
# the one that kills a process.
flight_add_test(sitl_flight_test LABEL integration SOURCES sitl_flight_test.cpp
  LIBS nlohmann_json::nlohmann_json flight::dds TIMEOUT 600 RUN_SERIAL)
target_compile_definitions(sitl_flight_test PRIVATE FLIGHT_SITL="$<TARGET_FILE:flight-sitl>"
  FLIGHT_FAULT_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/faults/plugins")
add_dependencies(sitl_flight_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight_plugin_pid_cascade
  flight_fault_plugins)

flight_add_test(flightctl_test LABEL integration SOURCES flightctl_test.cpp LIBS flight::dds nlohmann_json::nlohmann_json TIMEOUT 120
  RUN_SERIAL)
target_compile_definitions(flightctl_test PRIVATE FLIGHT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  FLIGHT_PLUGIN_DIR="${FLIGHT_PLUGIN_BUILD_DIR}")
add_dependencies(flightctl_test flightctl flight-sim flight-mocap flight-estimator flightd flight-ground flight_plugin_pid_cascade)

# Hot-swap through every ordered pair of the four quadrotor controllers (deploy/missions/swap_tour.yaml).
flight_add_test(swap_flight_test LABEL integration SOURCES swap_flight_test.cpp
  LIBS nlohmann_json::nlohmann_json TIMEOUT 900 RUN_SERIAL)
target_compile_definitions(swap_flight_test PRIVATE FLIGHT_SITL="$<TARGET_FILE:flight-sitl>"
  FLIGHT_PLUGIN_BUILD_DIR="${FLIGHT_PLUGIN_BUILD_DIR}")
add_dependencies(swap_flight_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight-plugin-vet
  flight_plugin_pid_cascade flight_plugin_lqr flight_plugin_state_feedback_observer flight_plugin_lpf_pid)

# Hot-swap with hostile plugins and 200 swaps in a row, against a real-time stack.
flight_add_test(swap_faults_test LABEL faults SOURCES swap_faults_test.cpp
  LIBS flight::dds nlohmann_json::nlohmann_json TIMEOUT 600 RUN_SERIAL)
target_compile_definitions(swap_faults_test PRIVATE FLIGHT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  FLIGHT_PLUGIN_DIR="${FLIGHT_PLUGIN_BUILD_DIR}" FLIGHT_FAULT_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/faults/plugins")
add_dependencies(swap_faults_test flightctl flight-sim flight-mocap flight-estimator flightd flight-plugin-vet
  flight_plugin_pid_cascade flight_plugin_lqr flight_fault_plugins)

# Seed 002's 2-DOF helicopter through every process (deploy/missions/heli2dof_steps.yaml).
flight_add_test(heli_flight_test LABEL integration SOURCES heli_flight_test.cpp
  LIBS nlohmann_json::nlohmann_json TIMEOUT 600 RUN_SERIAL)
target_compile_definitions(heli_flight_test PRIVATE FLIGHT_SITL="$<TARGET_FILE:flight-sitl>"
  FLIGHT_PLUGIN_BUILD_DIR="${FLIGHT_PLUGIN_BUILD_DIR}")
add_dependencies(heli_flight_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight-plugin-vet
  flight_plugin_pid_cascade flight_plugin_heli2dof_lpf_pid)

# trigger: estimate in a real-time flight (daemon/loop_trigger.hpp).
flight_add_test(trigger_flight_test LABEL integration SOURCES trigger_flight_test.cpp
  LIBS nlohmann_json::nlohmann_json TIMEOUT 300 RUN_SERIAL)
target_compile_definitions(trigger_flight_test PRIVATE FLIGHT_SITL="$<TARGET_FILE:flight-sitl>"
  FLIGHT_PLUGIN_BUILD_DIR="${FLIGHT_PLUGIN_BUILD_DIR}")
add_dependencies(trigger_flight_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight_plugin_pid_cascade
  flight_plugin_heli2dof_lpf_pid)
