file(GLOB FLIGHT_IDL_FILES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/idl/*.idl")
set(idl_cpp "${CMAKE_CURRENT_BINARY_DIR}/idl_texts.cpp")
add_custom_command(
  OUTPUT "${idl_cpp}"
  COMMAND ${CMAKE_COMMAND} -DOUT=${idl_cpp} "-DIDL_FILES=${FLIGHT_IDL_FILES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  DEPENDS ${FLIGHT_IDL_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  COMMENT "embedding IDL texts"
  VERBATIM)

# Everything but main, so that tests can use the topic table, the CSV export and recover.
add_library(flight_recorder_core STATIC "${idl_cpp}" topic_table.cpp recording_tools.cpp)
target_include_directories(flight_recorder_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flight_recorder_core PUBLIC flight::rec flight::dds flight::idl PRIVATE flight_warnings)

add_executable(flight-recorder flight_recorder_main.cpp)
target_link_libraries(flight-recorder PRIVATE flight_recorder_core CLI11::CLI11 spdlog::spdlog Threads::Threads flight_warnings)
target_compile_definitions(flight-recorder PRIVATE FLIGHT_VERSION="${PROJECT_VERSION}")
install(TARGETS flight-recorder RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
