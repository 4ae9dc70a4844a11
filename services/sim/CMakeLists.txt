add_executable(flight-sim flight_sim_main.cpp sim_plant.cpp)
target_link_libraries(flight-sim PRIVATE flight::model flight::mission flight::dds flight::idl flight::rt CLI11::CLI11 spdlog::spdlog flight_warnings)
install(TARGETS flight-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
