add_library(flight_ground_pattern STATIC ground_pattern.cpp)
target_include_directories(flight_ground_pattern PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flight_ground_pattern PUBLIC flight::mission PRIVATE flight_warnings)

add_executable(flight-ground flight_ground_main.cpp)
target_link_libraries(flight-ground PRIVATE flight_ground_pattern flight::link flight::dds flight::idl flight::mission CLI11::CLI11 spdlog::spdlog flight_warnings)
install(TARGETS flight-ground RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
