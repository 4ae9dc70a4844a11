# DDS-Security as deploy/security/make-keys.sh sets it up: who may publish and read what, and a
# secured flight. Runs the real processes (flight-motors, flight-sitl's stack) with the keys.
flight_add_test(dds_security_test LABEL faults SOURCES dds_security_test.cpp
  LIBS flight::dds flight::idl nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(dds_security_test flight-motors flight-sitl flight-sim flight-mocap flight-estimator flightd
  flight_plugin_pid_cascade)
