# Fault tests (label `faults`): hostile plugins, bad estimates, lying controllers, bad configs.
# The hostile plugins are built into the build tree only (see plugins/CMakeLists.txt).
set(FLIGHT_FAULT_PLUGIN_DIR "${CMAKE_CURRENT_BINARY_DIR}/plugins")
add_subdirectory(plugins)

flight_add_test(fault_plugin_loader_test LABEL faults
  SOURCES plugin_loader_test.cpp
  LIBS flight_daemon_core)

flight_add_test(fault_flight_core_test LABEL faults
  SOURCES flight_core_faults_test.cpp
  LIBS flight_daemon_core flight::model)

flight_add_test(fault_flightd_process_test LABEL faults
  SOURCES flightd_process_test.cpp
  LIBS flight::dds
  TIMEOUT 120)

flight_add_test(fault_safety_envelope_test LABEL faults
  SOURCES safety_envelope_test.cpp
  LIBS flight_daemon_core flight::model)

flight_add_test(fault_resume_state_test LABEL faults
  SOURCES resume_state_test.cpp
  LIBS flight_daemon_core)

foreach(t fault_plugin_loader_test fault_flight_core_test fault_flightd_process_test fault_safety_envelope_test)
  target_compile_definitions(${t} PRIVATE
    FLIGHT_FAULT_PLUGIN_DIR="${FLIGHT_FAULT_PLUGIN_DIR}"
    FLIGHT_PID_CASCADE_SO="${FLIGHT_PLUGIN_BUILD_DIR}/pid_cascade.so")
  add_dependencies(${t} flight_fault_plugins flight_plugin_pid_cascade)
endforeach()

target_compile_definitions(fault_flightd_process_test PRIVATE FLIGHTD_BIN="$<TARGET_FILE:flightd>")
add_dependencies(fault_flightd_process_test flightd)

flight_add_test(fault_lockstep_repeat_test LABEL faults
  SOURCES lockstep_repeat_test.cpp
  LIBS flight_daemon_core)

flight_add_test(fault_plugin_vetting_test LABEL faults
  SOURCES plugin_vetting_test.cpp
  LIBS flight_daemon_core)
target_compile_definitions(fault_plugin_vetting_test PRIVATE
  FLIGHT_FAULT_PLUGIN_DIR="${FLIGHT_FAULT_PLUGIN_DIR}"
  FLIGHT_PID_CASCADE_SO="${FLIGHT_PLUGIN_BUILD_DIR}/pid_cascade.so"
  FLIGHT_PLUGIN_VET_BIN="$<TARGET_FILE:flight-plugin-vet>"
  FLIGHT_HELI_LPF_PID_SO="${FLIGHT_PLUGIN_BUILD_DIR}/heli2dof_lpf_pid.so")
add_dependencies(fault_plugin_vetting_test flight_fault_plugins flight_plugin_pid_cascade flight-plugin-vet
  flight_plugin_heli2dof_lpf_pid)

flight_add_test(fault_controller_switch_test LABEL faults
  SOURCES controller_switch_test.cpp
  LIBS flight_daemon_core flight::model)
target_compile_definitions(fault_controller_switch_test PRIVATE
  FLIGHT_FAULT_PLUGIN_DIR="${FLIGHT_FAULT_PLUGIN_DIR}"
  FLIGHT_PID_CASCADE_SO="${FLIGHT_PLUGIN_BUILD_DIR}/pid_cascade.so"
  FLIGHT_LQR_SO="${FLIGHT_PLUGIN_BUILD_DIR}/lqr.so")
add_dependencies(fault_controller_switch_test flight_fault_plugins flight_plugin_pid_cascade flight_plugin_lqr)

# The 2-DOF helicopter as a flightd vehicle (daemon/heli_core.cpp) and the plugin ABI 1.1.
flight_add_test(heli_core_test LABEL faults
  SOURCES heli_core_test.cpp
  LIBS flight_daemon_core flight::model flight::mission)
target_compile_definitions(heli_core_test PRIVATE
  FLIGHT_FAULT_PLUGIN_DIR="${FLIGHT_FAULT_PLUGIN_DIR}"
  FLIGHT_PID_CASCADE_SO="${FLIGHT_PLUGIN_BUILD_DIR}/pid_cascade.so"
  FLIGHT_HELI_LPF_PID_SO="${FLIGHT_PLUGIN_BUILD_DIR}/heli2dof_lpf_pid.so")
add_dependencies(heli_core_test flight_fault_plugins flight_plugin_pid_cascade flight_plugin_heli2dof_lpf_pid)

# `trigger: estimate` (daemon/loop_trigger.hpp): the rule with made-up times, and the real-time
# loop that sleeps on it.
flight_add_test(loop_trigger_test LABEL unit
  SOURCES loop_trigger_test.cpp
  LIBS flight_daemon_core)

# Plugin params against the plugin's params.yaml (daemon/plugin_params_check.hpp); and every
# plugin created by load_plugin from the defaults its params.yaml documents.
flight_add_test(plugin_params_check_test LABEL unit
  SOURCES plugin_params_check_test.cpp
  LIBS flight_daemon_core yaml-cpp)
target_compile_definitions(fault_plugin_loader_test PRIVATE FLIGHT_PLUGIN_BUILD_DIR="${FLIGHT_PLUGIN_BUILD_DIR}")
target_link_libraries(fault_plugin_loader_test PRIVATE yaml-cpp)
add_dependencies(fault_plugin_loader_test flight_plugin_lqr flight_plugin_state_feedback_observer flight_plugin_lpf_pid
  flight_plugin_heli2dof_lpf_pid)
