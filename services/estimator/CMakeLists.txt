add_library(flight_estimator_core STATIC pose_filter.cpp)
target_include_directories(flight_estimator_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flight_estimator_core PUBLIC Eigen3::Eigen PRIVATE flight_warnings)

add_executable(flight-estimator flight_estimator_main.cpp)
target_link_libraries(flight-estimator PRIVATE flight_estimator_core flight::rt flight::dds flight::idl CLI11::CLI11 spdlog::spdlog flight_warnings)
install(TARGETS flight-estimator RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
