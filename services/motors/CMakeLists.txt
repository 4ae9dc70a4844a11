# The driver's logic is a library so that tests run it against simulated ESCs on an in-memory bus.
add_library(flight_motors_core STATIC motor_driver.cpp)
target_include_directories(flight_motors_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flight_motors_core PUBLIC flight::can PRIVATE spdlog::spdlog flight_warnings)

add_executable(flight-motors flight_motors_main.cpp)
target_link_libraries(flight-motors PRIVATE flight_motors_core flight::model flight::dds flight::idl flight::rt
  CLI11::CLI11 spdlog::spdlog yaml-cpp nlohmann_json::nlohmann_json flight_warnings)
install(TARGETS flight-motors RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
