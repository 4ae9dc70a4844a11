# What a companion computer gets: /etc/flight (conffiles), the CAN network example, and the
# Debian package (cpack -G DEB, or the `package` target) around everything installed.
set(FLIGHT_ETC_DIR /etc/flight)
install(FILES
  etc/flightd.yaml etc/flight.env etc/flight-sim.env etc/flight-mocap.env etc/flight-estimator.env
  etc/flight-recorder.env etc/flight-motors.env
  DESTINATION ${FLIGHT_ETC_DIR})
install(FILES models/quadrotor.yaml models/heli2dof.yaml DESTINATION ${FLIGHT_ETC_DIR}/models)
install(FILES missions/default.yaml missions/hover_long.yaml missions/heli2dof_steps.yaml DESTINATION ${FLIGHT_ETC_DIR}/missions)
install(FILES network/80-flight-can0.network DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
# DDS-Security keys for this vehicle (docs/dds-security.md): flight-make-keys /etc/flight/security.
install(PROGRAMS security/make-keys.sh DESTINATION sbin RENAME flight-make-keys)

# dpkg keeps an operator's edits to these across upgrades only if it knows them as conffiles.
set(conffiles
  flightd.yaml flight.env flight-sim.env flight-mocap.env flight-estimator.env flight-recorder.env
  flight-motors.env models/quadrotor.yaml models/heli2dof.yaml missions/default.yaml missions/hover_long.yaml missions/heli2dof_steps.yaml)
list(TRANSFORM conffiles PREPEND "${FLIGHT_ETC_DIR}/")
list(JOIN conffiles "\n" conffiles_text)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/debian/conffiles "${conffiles_text}\n")
foreach(script postinst prerm postrm)
  configure_file(debian/${script} ${CMAKE_CURRENT_BINARY_DIR}/debian/${script} COPYONLY
    FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME flightd)
set(CPACK_PACKAGE_VENDOR "flightd")
set(CPACK_PACKAGE_CONTACT "flightd maintainers <flightd@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "real-time multirotor flight controller (flightd) and its services")
set(CPACK_PACKAGE_DESCRIPTION "flightd runs a controller plugin in a real-time loop and talks DDS to the estimator, motion capture, simulator and recorder, each a systemd service.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# useradd (postinst) comes from passwd.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "passwd")
# flight-make-keys needs openssl; a vehicle that runs without DDS-Security does not.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "openssl")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${CMAKE_CURRENT_BINARY_DIR}/debian/conffiles ${CMAKE_CURRENT_BINARY_DIR}/debian/postinst
  ${CMAKE_CURRENT_BINARY_DIR}/debian/prerm ${CMAKE_CURRENT_BINARY_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
