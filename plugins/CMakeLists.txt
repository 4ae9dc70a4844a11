# The ABI header is a C header; the C++ helper adds a base class and the export macro.
add_library(flight_plugin_api INTERFACE)
add_library(flight::plugin_api ALIAS flight_plugin_api)
target_include_directories(flight_plugin_api INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)

# flight_embed_params_schema(target yaml): compiles the YAML file into target as the text its
# flight_plugin_params_schema() returns (plugin_api.h), so that the schema flightd checks params
# against cannot go missing from, or drift away from, the library it describes.
function(flight_embed_params_schema target yaml)
  get_filename_component(yaml "${yaml}" ABSOLUTE)
  set(out "${CMAKE_CURRENT_BINARY_DIR}/${target}_params_schema.c")
  set(script "${PROJECT_SOURCE_DIR}/cmake/EmbedParamsSchema.cmake")
  add_custom_command(OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -DIN=${yaml} -DOUT=${out} -P ${script}
    DEPENDS "${yaml}" "${script}"
    COMMENT "Embedding the params schema of ${target}"
    VERBATIM)
  target_sources(${target} PRIVATE "${out}")
endfunction()

# flight_add_plugin(name sources...): MODULE library name.so (no lib prefix) in build/plugins,
# exporting only flight_plugin_entry and flight_plugin_params_schema (version script) and linked
# with -z defs so that a missing symbol fails the build, not the load. The plugin directory's
# params.yaml, if there is one, becomes the schema.
function(flight_add_plugin name)
  set(target flight_plugin_${name})
  add_library(${target} MODULE ${ARGN})
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${name}
    LIBRARY_OUTPUT_DIRECTORY ${FLIGHT_PLUGIN_BUILD_DIR}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_libraries(${target} PRIVATE flight::plugin_api flight::control Eigen3::Eigen yaml-cpp flight_warnings)
  target_link_options(${target} PRIVATE -Wl,-z,defs
    -Wl,--version-script=${PROJECT_SOURCE_DIR}/plugins/plugin.version)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/params.yaml")
    flight_embed_params_schema(${target} "${CMAKE_CURRENT_SOURCE_DIR}/params.yaml")
  endif()
  install(TARGETS ${target} LIBRARY DESTINATION ${FLIGHT_PLUGIN_INSTALL_DIR})
endfunction()

add_subdirectory(pid_cascade)
flight_add_subdirectories_if_present(lqr state_feedback_observer lpf_pid heli2dof_lpf_pid)
