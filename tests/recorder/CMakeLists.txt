# flight::rec and flight-recorder: the MCAP writer/reader in-process, the recorder beside a
# lockstep flight, and an external reader (node, @mcap/core) checking our files.
flight_add_test(mcap_test LABEL unit
  SOURCES mcap_test.cpp
  LIBS flight_recorder_core)

flight_add_test(recording_check_test LABEL unit
  SOURCES recording_check_test.cpp
  LIBS flight_sitl_core flight::rec)

flight_add_test(recorder_flight_test LABEL integration TIMEOUT 300
  SOURCES recorder_flight_test.cpp
  LIBS flight_recorder_core flight::dds nlohmann_json::nlohmann_json)
add_dependencies(recorder_flight_test flight-recorder flight-sitl flight-sim flight-mocap flight-estimator flightd flight-fit
  flight_plugin_pid_cascade)

find_program(FLIGHT_NODE node)
find_program(FLIGHT_NPM npm)
if(FLIGHT_NODE AND FLIGHT_NPM)
  add_test(NAME recorder_external_reader
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/external_reader_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(recorder_external_reader PROPERTIES LABELS integration TIMEOUT 600)
else()
  message(STATUS "node/npm not found: recorder_external_reader test skipped (deploy/install-deps.sh installs them)")
endif()

# libFuzzer target for the reader, when clang is on the machine (the main build may use gcc).
find_program(FLIGHT_CLANGXX NAMES clang++ clang++-14)
if(FLIGHT_CLANGXX)
  set(fuzz_src ${CMAKE_CURRENT_SOURCE_DIR}/mcap_reader_fuzz.cpp ${PROJECT_SOURCE_DIR}/lib/rec/src/mcap_reader.cpp
    ${PROJECT_SOURCE_DIR}/lib/rec/src/mcap_format.cpp)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/mcap_reader_fuzzer
    COMMAND ${FLIGHT_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -I${PROJECT_SOURCE_DIR}/lib/rec/include
      ${fuzz_src} -lz -lzstd -llz4 -o ${CMAKE_CURRENT_BINARY_DIR}/mcap_reader_fuzzer
    DEPENDS ${fuzz_src}
    COMMENT "clang libFuzzer: mcap_reader_fuzz"
    VERBATIM)
  add_custom_target(mcap_reader_fuzz DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/mcap_reader_fuzzer)
endif()
