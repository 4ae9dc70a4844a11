# flight-design: the design routines and the papers' numbers (issue: controllers).
find_package(Ceres REQUIRED)
add_library(flight_papers papers_seed000.cpp papers_seed002.cpp papers_seed001_004.cpp lpf_pid_hinf.cpp
  robustness_seed002.cpp)
target_include_directories(flight_papers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flight_papers PUBLIC flight::control PUBLIC flight::model PRIVATE flight::link flight::plot Ceres::ceres flight_warnings)

add_executable(flight-design flight_design_main.cpp)
target_link_libraries(flight-design PRIVATE flight_papers CLI11::CLI11 nlohmann_json::nlohmann_json flight_warnings)
install(TARGETS flight-design RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
