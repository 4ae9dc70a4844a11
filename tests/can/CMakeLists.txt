# The CAN side: DroneCAN codec and transport (unit), flight-motors' driver against simulated
# ESCs on an in-memory bus (unit), and the same programs on a real SocketCAN bus in a Linux
# guest that has one (socketcan-vm: this machine's kernel has no CAN).
flight_add_test(can_codec_test LABEL unit SOURCES codec_test.cpp LIBS flight::can)
flight_add_test(can_transfer_test LABEL unit SOURCES transfer_test.cpp LIBS flight::can)
flight_add_test(can_driver_escs_test LABEL unit SOURCES driver_escs_test.cpp LIBS flight_motors_core flight_sim_escs)

# Built here, run in the guest (vm/): the SocketCAN tests and the capture checker.
add_executable(can_socket_test socketcan_test.cpp)
target_link_libraries(can_socket_test PRIVATE GTest::gtest GTest::gtest_main flight_motors_core flight_sim_escs flight_warnings)
add_executable(flight-can-check can_log_check.cpp)
target_link_libraries(flight-can-check PRIVATE flight::can CLI11::CLI11 flight_warnings)

# The guest boots in a few seconds, then flies the CAN mission in lockstep at 50 Hz, every check
# strict (FLIGHT_CAN_VM_REALTIME=1 adds the same flight in real time, KNOWN when the guest starves).
# 77 means it cannot run on this machine (no qemu or candump: deploy/install-deps.sh installs them).
add_test(NAME socketcan_vm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vm/run-can-vm.sh ${PROJECT_BINARY_DIR})
set_tests_properties(socketcan_vm PROPERTIES LABELS socketcan-vm TIMEOUT 900 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# The frame decoder and reassembler under libFuzzer for a bounded time (faults: hostile input).
add_test(NAME can_frame_fuzz COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run-fuzz.sh ${PROJECT_BINARY_DIR} 60)
set_tests_properties(can_frame_fuzz PROPERTIES LABELS faults TIMEOUT 300 SKIP_RETURN_CODE 77)

# Flights through the CAN code path on this machine (loopback UDP bus): in real time, and in
# lockstep (twice, for determinism; and once with a RawCommand lost).
flight_add_test(can_flight_test LABEL integration SOURCES can_flight_test.cpp LIBS nlohmann_json::nlohmann_json
  TIMEOUT 500 RUN_SERIAL)
add_dependencies(can_flight_test flight-sitl flight-sim flight-mocap flight-estimator flightd flight-motors flight_plugin_pid_cascade)
