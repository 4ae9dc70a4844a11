# Hostile and broken controller plugins for the fault tests. They are built like real plugins
# (MODULE, no lib prefix, -z defs) but land in ${FLIGHT_FAULT_PLUGIN_DIR} in the build tree, never in
# the real plugin directory, and are never installed.
add_custom_target(flight_fault_plugins)

function(flight_add_fault_plugin name)
  cmake_parse_arguments(ARG "NO_VERSION_SCRIPT" "" "SOURCES;LIBS" ${ARGN})
  set(target flight_fault_plugin_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${name}
    LIBRARY_OUTPUT_DIRECTORY ${FLIGHT_FAULT_PLUGIN_DIR}
    C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_libraries(${target} PRIVATE flight::plugin_api flight_warnings ${ARG_LIBS})
  target_link_options(${target} PRIVATE -Wl,-z,defs)
  if(NOT ARG_NO_VERSION_SCRIPT)
    target_link_options(${target} PRIVATE -Wl,--version-script=${PROJECT_SOURCE_DIR}/plugins/plugin.version)
  endif()
  add_dependencies(flight_fault_plugins ${target})
endfunction()

flight_add_fault_plugin(bad_abi SOURCES bad_abi.c)
flight_add_fault_plugin(no_entry SOURCES no_entry.c NO_VERSION_SCRIPT)
flight_add_fault_plugin(create_fails SOURCES create_fails.c)
flight_add_fault_plugin(incomplete SOURCES incomplete.c)
flight_add_fault_plugin(nan_output SOURCES nan_output.c)
flight_add_fault_plugin(throws SOURCES throws.cpp LIBS Eigen3::Eigen yaml-cpp)

# Hot-swap fixtures: pid_cascade wrapped so that it misbehaves in one named way (misbehaves.c).
foreach(mode segv_create segv_step hang nan_later drift alloc_bomb huge_initial huge_later slow exit_step exit_create
    climb grounded segv_hover exit_hover)
  string(TOUPPER ${mode} MODE)
  flight_add_fault_plugin(${mode} SOURCES misbehaves.c LIBS ${CMAKE_DL_LIBS})
  target_compile_definitions(flight_fault_plugin_${mode} PRIVATE FAULT_MODE=${MODE} FAULT_NAME="${mode}"
    FAULT_INNER_PLUGIN="${FLIGHT_PLUGIN_BUILD_DIR}/pid_cascade.so")
  add_dependencies(flight_fault_plugin_${mode} flight_plugin_pid_cascade)
endforeach()

# The 2-DOF helicopter's fixtures: fixed motor voltages (NaN on request), and a plugin built
# against ABI 1.0's structs, which a 1.1 host must still load.
flight_add_fault_plugin(heli_volts SOURCES heli_volts.c)
flight_add_fault_plugin(abi_1_0 SOURCES abi_1_0.c)
