# systemd units: one per process, targets for the common set, hardware and simulation.
set(FLIGHT_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING "where the units are installed, under the prefix")
set(FLIGHT_UNITS
  flightd.service flight-estimator.service flight-mocap.service flight-sim.service
  flight-recorder.service flight-motors.service
  flight.target flight-hardware.target flight-simulation.target)
list(TRANSFORM FLIGHT_UNITS PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/" OUTPUT_VARIABLE unit_files)
install(FILES ${unit_files} DESTINATION ${FLIGHT_SYSTEMD_UNIT_DIR})
# An example, not active: CPU affinity depends on the board.
install(FILES examples/flightd.service.d/cpu-affinity.conf DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples/flightd.service.d)
# The project README and docs/ go with the package; docs/systemd.md is the deployment guide (the
# units' Documentation=).
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs DESTINATION ${CMAKE_INSTALL_DOCDIR})
