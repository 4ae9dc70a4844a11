# Integration tests: several processes talking over Fast DDS on a domain of their own.

# The far end of dds_roundtrip_test: echoes every IDL type back (see dds_echo.cpp).
add_executable(flight-test-dds-echo dds_echo.cpp)
target_link_libraries(flight-test-dds-echo PRIVATE flight::dds flight::idl flight_warnings)

# Messages: a round trip of every IDL type through Fast DDS between two processes.
flight_add_test(dds_roundtrip_test LABEL integration
  SOURCES dds_roundtrip_test.cpp
  LIBS flight::dds flight::idl)
add_dependencies(dds_roundtrip_test flight-test-dds-echo)
target_compile_definitions(dds_roundtrip_test PRIVATE
  FLIGHT_DDS_ECHO_PATH="$<TARGET_FILE:flight-test-dds-echo>")

# flight-sim's 2-DOF helicopter plant in lockstep, answered over DDS by the test.
flight_add_test(heli_sim_test LABEL integration
  SOURCES heli_sim_test.cpp
  LIBS flight::dds flight::idl flight::model TIMEOUT 120)
add_dependencies(heli_sim_test flight-sim)
target_compile_definitions(heli_sim_test PRIVATE FLIGHT_SIM="$<TARGET_FILE:flight-sim>")

# The systemd units' UDP-only transport: a flightd restarted after a stop-and-kill hears its peers.
flight_add_test(dds_transport_test LABEL integration SOURCES dds_transport_test.cpp LIBS flight::dds TIMEOUT 180)
add_dependencies(dds_transport_test flight-sim flight-mocap flight-estimator flightd flightctl flight_plugin_pid_cascade)

# The sensor path's real-time delivery: the thread delivering a reader's samples becomes SCHED_FIFO.
flight_add_test(delivery_priority_test LABEL integration SOURCES delivery_priority_test.cpp LIBS flight::dds flight::idl TIMEOUT 60)
add_dependencies(delivery_priority_test flight-sim)

# Vehicle namespaces: stacks in two namespaces on one domain do not hear each other.
flight_add_test(vehicle_namespace_test LABEL integration SOURCES vehicle_namespace_test.cpp LIBS flight::dds flight::idl TIMEOUT 60)

# Discovery through a Fast DDS discovery server: clients match through it only; a flight through it
# flies as one over multicast.
flight_add_test(discovery_server_test LABEL integration SOURCES discovery_server_test.cpp
  LIBS flight::dds flight::idl nlohmann_json::nlohmann_json TIMEOUT 240)
add_dependencies(discovery_server_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight_plugin_pid_cascade)

# A writer's last samples reach a slow reader although its process ends right after writing them.
flight_add_test(dds_shutdown_test LABEL integration SOURCES dds_shutdown_test.cpp LIBS flight::dds flight::idl TIMEOUT 60)
