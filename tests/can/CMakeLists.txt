# The CAN side: DroneCAN codec and transport (unit), flight-motors' driver against simulated
# ESCs on an in-memory bus (unit), and the same programs on a real SocketCAN bus in a Linux
# guest that has one (socketcan-vm: this machine's kernel has no CAN).
flight_add_test(can_codec_test LABEL unit SOURCES codec_test.cpp LIBS flight::can)
flight_add_test(can_transfer_test LABEL unit SOURCES transfer_test.cpp LIBS flight::can)
flight_add_test(can_driver_escs_test LABEL unit SOURCES driver_escs_test.cpp LIBS flight_motors_core flight_sim_escs)
