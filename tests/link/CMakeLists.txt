flight_add_test(link_model_test LABEL unit SOURCES link_model_test.cpp LIBS flight::link yaml-cpp)
flight_add_test(loss_flight_test LABEL integration SOURCES loss_flight_test.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 600)
add_dependencies(loss_flight_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight_plugin_lqr)

flight_add_test(input_failsafe_test LABEL unit SOURCES input_failsafe_test.cpp LIBS flight_daemon_core flight::model flight::mission)
target_compile_definitions(input_failsafe_test PRIVATE FLIGHT_PID_CASCADE_SO="${FLIGHT_PLUGIN_BUILD_DIR}/pid_cascade.so")
add_dependencies(input_failsafe_test flight_plugin_pid_cascade)
flight_add_test(failsafe_flight_test LABEL integration SOURCES failsafe_flight_test.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 600)
add_dependencies(failsafe_flight_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight-ground flight_plugin_pid_cascade)
flight_add_test(ground_pattern_test LABEL unit SOURCES ground_pattern_test.cpp LIBS flight_ground_pattern)
flight_add_test(follow_report_test LABEL unit SOURCES follow_report_test.cpp LIBS flight_sitl_core)
flight_add_test(formation_report_test LABEL unit SOURCES formation_report_test.cpp LIBS flight_sitl_core)
flight_add_test(formation_flight_test LABEL integration SOURCES formation_flight_test.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 900)
add_dependencies(formation_flight_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight-ground flight_plugin_lqr)
target_compile_definitions(formation_flight_test PRIVATE FORMATION_SLOW_MPS=0.75 FORMATION_FAST_MPS=2.0)

# Each vehicle in a network namespace of its own (root: ip netns); the formation over UDP links.
add_test(NAME netns_formation COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_formation.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(netns_formation PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)
