add_executable(flight-can-bench flight_can_bench.cpp)
target_link_libraries(flight-can-bench PRIVATE flight_motors_core CLI11::CLI11 flight_warnings)
