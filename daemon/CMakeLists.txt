# The daemon's logic as a library, so that tests can drive one cycle without threads or DDS.
add_library(flight_daemon_core STATIC config.cpp resume_state.cpp loop_trigger.cpp plugin_loader.cpp controller_switch.cpp plugin_vetting.cpp plugin_manager.cpp flight_core.cpp safety_envelope.cpp fallback_controller.cpp plugin_guard.cpp heli_core.cpp control_loop.cpp status_json.cpp request_server.cpp)
target_include_directories(flight_daemon_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flight_daemon_core
  PUBLIC flight::model flight::mission flight::rt flight::plugin_api flight::idl nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp spdlog::spdlog ${CMAKE_DL_LIBS} flight_warnings)
# Plugin params against the plugin's own params.yaml, before create() (plugin_params_check.hpp).
target_sources(flight_daemon_core PRIVATE plugin_params_check.cpp)

# systemd's notify protocol (READY=1, WATCHDOG=1): a library of its own so that the watchdog's
# decision is tested without a service manager.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(flight_service_notify STATIC service_notify.cpp)
target_include_directories(flight_service_notify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flight_service_notify PRIVATE PkgConfig::LIBSYSTEMD spdlog::spdlog flight_warnings)

add_executable(flightd flightd_main.cpp)
target_link_libraries(flightd PRIVATE flight_service_notify flight_daemon_core flight::dds flight::idl CLI11::CLI11 spdlog::spdlog flight_warnings)

# Runs a candidate plugin in its own process before flightd lets it fly (plugin_vetting.hpp).
add_executable(flight-plugin-vet plugin_vet_main.cpp)
target_link_libraries(flight-plugin-vet PRIVATE flight_daemon_core CLI11::CLI11 flight_warnings)

add_executable(flightctl flightctl_main.cpp)
target_link_libraries(flightctl PRIVATE flight::dds flight::idl flight::rt CLI11::CLI11 nlohmann_json::nlohmann_json flight_warnings)

install(TARGETS flightd flightctl flight-plugin-vet RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
