add_library(flight_sitl_core STATIC flight_metrics.cpp flight_plot.cpp process_group.cpp follow_report.cpp formation_report.cpp
  heli_metrics.cpp recording_check.cpp)
target_include_directories(flight_sitl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flight_sitl_core PUBLIC nlohmann_json::nlohmann_json flight::mission PRIVATE flight::plot flight::control flight::dds flight::rec flight_warnings)

add_executable(flight-sitl flight_sitl_main.cpp heli_flight.cpp)
target_link_libraries(flight-sitl PRIVATE flight_sitl_core flight::link flight::mission flight::model flight::dds flight::idl Eigen3::Eigen CLI11::CLI11 yaml-cpp flight_warnings)
# The source tree's data, for a build tree that is not next to it (cmake -B /tmp/b).
target_compile_definitions(flight-sitl PRIVATE FLIGHT_SOURCE_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
install(TARGETS flight-sitl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
