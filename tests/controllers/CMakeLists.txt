# The controller plugins of seeds 001 and 004 and the design routines behind them.
flight_add_test(control_design_test LABEL unit SOURCES design_test.cpp LIBS flight::control)
flight_add_test(control_papers_test LABEL papers SOURCES papers_test.cpp LIBS flight::control flight::model)
# Seed 002's numbers (services/design/papers_seed002.hpp) and flight-design papers --json.
flight_add_test(papers_seed002_test LABEL papers SOURCES papers_seed002_test.cpp
  LIBS flight_papers flight::control flight::model nlohmann_json::nlohmann_json)
target_compile_definitions(papers_seed002_test PRIVATE FLIGHT_DESIGN="$<TARGET_FILE:flight-design>")
add_dependencies(papers_seed002_test flight-design)

set(_flight_ctl_plugins flight_plugin_lqr flight_plugin_state_feedback_observer flight_plugin_pid_cascade
  flight_plugin_lpf_pid)
flight_add_test(control_plugins_test LABEL unit SOURCES plugins_test.cpp LIBS flight_daemon_core flight::plugin_api flight::model ${CMAKE_DL_LIBS})
target_compile_definitions(control_plugins_test PRIVATE FLIGHT_PLUGIN_BUILD_DIR="${FLIGHT_PLUGIN_BUILD_DIR}")
add_dependencies(control_plugins_test ${_flight_ctl_plugins})

flight_add_test(plugin_cycle_no_alloc_test LABEL unit SOURCES plugin_cycle_no_alloc_test.cpp
  LIBS flight_daemon_core flight::mission)
target_compile_definitions(plugin_cycle_no_alloc_test PRIVATE FLIGHT_PLUGIN_BUILD_DIR="${FLIGHT_PLUGIN_BUILD_DIR}")
add_dependencies(plugin_cycle_no_alloc_test ${_flight_ctl_plugins})

# step() timing of every plugin: a benchmark, not a test (build/bin/bench_plugin_step).
if(FLIGHT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_plugin_step bench_plugin_step.cpp)
  target_link_libraries(bench_plugin_step PRIVATE benchmark::benchmark flight::plugin_api ${CMAKE_DL_LIBS} flight_warnings)
  target_compile_definitions(bench_plugin_step PRIVATE FLIGHT_PLUGIN_BUILD_DIR="${FLIGHT_PLUGIN_BUILD_DIR}")
  add_dependencies(bench_plugin_step ${_flight_ctl_plugins})
endif()

flight_add_test(sitl_controllers_test LABEL integration SOURCES sitl_controllers_test.cpp
  LIBS nlohmann_json::nlohmann_json TIMEOUT 900)
target_compile_definitions(sitl_controllers_test PRIVATE FLIGHT_SITL="$<TARGET_FILE:flight-sitl>"
  FLIGHT_PLUGIN_BUILD_DIR="${FLIGHT_PLUGIN_BUILD_DIR}")
add_dependencies(sitl_controllers_test flight-sitl flight-sim flight-mocap flight-estimator flightd ${_flight_ctl_plugins})
# Seeds 001 and 004's numbers and delay margins (services/design/papers_seed001_004.hpp).
flight_add_test(papers_seed001_004_test LABEL papers SOURCES papers_seed001_004_test.cpp
  LIBS flight_papers flight::control flight::model nlohmann_json::nlohmann_json)
target_compile_definitions(papers_seed001_004_test PRIVATE FLIGHT_DESIGN="$<TARGET_FILE:flight-design>")
add_dependencies(papers_seed001_004_test flight-design)
# Seed 000's numbers (services/design/papers_seed000.hpp) and seed 002's robustness study on the
# nonlinear helicopter (robustness_seed002.hpp), with their flight-design subcommands.
foreach(_t papers_seed000_test robustness_seed002_test)
  flight_add_test(${_t} LABEL papers SOURCES ${_t}.cpp LIBS flight_papers flight::control flight::model nlohmann_json::nlohmann_json)
  target_compile_definitions(${_t} PRIVATE FLIGHT_DESIGN="$<TARGET_FILE:flight-design>")
  add_dependencies(${_t} flight-design)
endforeach()
