# DroneCAN (UAVCAN v0) over classic CAN: the frame codec, the transfer layer and the buses.
# Only the C++ standard library and Linux headers: the fuzz target builds these sources alone.
add_library(flight_can
  src/bit_codec.cpp src/crc16.cpp src/messages.cpp src/transfer.cpp src/bus_load.cpp
  src/esc_calibration.cpp src/memory_bus.cpp src/socketcan_bus.cpp src/udp_bus.cpp)
add_library(flight::can ALIAS flight_can)
target_include_directories(flight_can PUBLIC include)
target_link_libraries(flight_can PUBLIC Threads::Threads PRIVATE flight_warnings)
