# The simulated DroneCAN ESCs are a library of their own so that tests can put them on an
# in-memory bus opposite flight-motors' driver.
add_library(flight_sim_escs STATIC simulated_escs.cpp raw_command_steps.cpp)
target_include_directories(flight_sim_escs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flight_sim_escs PUBLIC flight::can PRIVATE spdlog::spdlog flight_warnings)

add_executable(flight-sim flight_sim_main.cpp sim_plant.cpp)
target_link_libraries(flight-sim PRIVATE flight_sim_escs flight::model flight::mission flight::dds flight::idl flight::rt CLI11::CLI11 spdlog::spdlog flight_warnings)
install(TARGETS flight-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
