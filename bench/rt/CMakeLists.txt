add_executable(flight-bench-rt rt_bench_main.cpp dds_ping.cpp)
target_link_libraries(flight-bench-rt PRIVATE flight_sitl_core flight::dds flight::idl flight::rt CLI11::CLI11
  nlohmann_json::nlohmann_json flight_warnings)
add_dependencies(flight-bench-rt flight-sim flight-mocap flight-estimator flightd flightctl flight-plugin-vet
  flight_plugin_pid_cascade flight_plugin_lqr)

add_executable(flight-dds-ping dds_ping_main.cpp dds_ping.cpp)
target_link_libraries(flight-dds-ping PRIVATE flight::dds flight::idl flight::rt CLI11::CLI11 flight_warnings)
