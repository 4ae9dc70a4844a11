# flight_generate_idl(TARGET name [CONSTANTS files...] IDL files...)
# CONSTANTS files hold only constants: fastddsgen writes no PubSubTypes for them.
# Runs fastddsgen at build time on each IDL file and compiles the generated sources into one library.
# Generated code is never checked in; it lives under the build tree.
find_program(FASTDDSGEN fastddsgen REQUIRED)

function(flight_generate_idl)
  cmake_parse_arguments(ARG "" "TARGET" "IDL;CONSTANTS" ${ARGN})
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/generated/flight/msg")
  file(MAKE_DIRECTORY "${out_dir}")
  set(sources)
  foreach(idl IN LISTS ARG_CONSTANTS ARG_IDL)
    get_filename_component(abs "${idl}" ABSOLUTE)
    get_filename_component(name "${idl}" NAME_WE)
    set(gen "${out_dir}/${name}.cxx" "${out_dir}/${name}.h")
    if(NOT idl IN_LIST ARG_CONSTANTS)
      list(APPEND gen "${out_dir}/${name}PubSubTypes.cxx" "${out_dir}/${name}PubSubTypes.h")
    endif()
    add_custom_command(
      OUTPUT ${gen}
      COMMAND ${FASTDDSGEN} -replace -d "${out_dir}" -I "${CMAKE_CURRENT_SOURCE_DIR}" "${abs}"
      DEPENDS "${abs}"
      COMMENT "fastddsgen ${name}.idl"
      VERBATIM)
    list(APPEND sources ${gen})
  endforeach()
  add_library(${ARG_TARGET} SHARED ${sources})
  target_include_directories(${ARG_TARGET} PUBLIC
    "${CMAKE_CURRENT_BINARY_DIR}/generated"   # #include <flight/msg/ImuSample.h>
    "${out_dir}")                              # generated files include each other by bare name
  target_link_libraries(${ARG_TARGET} PUBLIC fastcdr fastrtps)
  target_compile_options(${ARG_TARGET} PRIVATE -w)
endfunction()
