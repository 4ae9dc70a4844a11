find_package(GTest REQUIRED)
include(GoogleTest)

# flight_add_test(name LABEL label SOURCES ... LIBS ...): one gtest binary, its tests labelled by kind
# (unit, integration, papers, faults) so that `ctest -L unit` runs one kind.
function(flight_add_test name)
  cmake_parse_arguments(ARG "RUN_SERIAL" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${ARG_LIBS} flight_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    FLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FLIGHT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  # RUN_SERIAL: tests that load the machine on purpose, or that fly in real time and so depend on
  # it not being loaded, run with nothing beside them even under ctest -j.
  if(ARG_RUN_SERIAL)
    set(serial RUN_SERIAL TRUE)
  else()
    set(serial)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT} ${serial} DISCOVERY_TIMEOUT 30)
endfunction()

add_subdirectory(unit)
add_subdirectory(flight)
add_subdirectory(integration)
add_subdirectory(faults)
flight_add_subdirectories_if_present(recorder controllers modelfit systemd can link security)
