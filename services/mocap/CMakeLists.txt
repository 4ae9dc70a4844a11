add_executable(flight-mocap flight_mocap_main.cpp)
target_link_libraries(flight-mocap PRIVATE flight::link flight::rt flight::dds flight::idl Eigen3::Eigen CLI11::CLI11 spdlog::spdlog flight_warnings)
install(TARGETS flight-mocap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
