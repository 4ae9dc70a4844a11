# Deployment tests: the watchdog's decision (unit), the units themselves (systemd), the Debian
# package (package), and the whole set under a real systemd in a throwaway VM (systemd-vm).
flight_add_test(service_notify_test LABEL unit SOURCES service_notify_test.cpp LIBS flight_service_notify)

find_program(SYSTEMD_ANALYZE systemd-analyze)
if(SYSTEMD_ANALYZE)
  add_test(NAME systemd_units COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_units.sh ${PROJECT_BINARY_DIR} 2.5)
  set_tests_properties(systemd_units PROPERTIES LABELS systemd TIMEOUT 120)
endif()

# The .deb: built by cpack from this build, checked for what a companion computer needs.
add_test(NAME debian_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_package.sh ${PROJECT_BINARY_DIR})
set_tests_properties(debian_package PROPERTIES LABELS package TIMEOUT 300)

# A real systemd as PID 1 in a qemu guest (no KVM: TCG). Needs root and deploy/install-deps.sh's
# VM packages; skipped (77) otherwise. The first run builds the guest image (a few minutes),
# later runs reuse it from FLIGHT_VM_CACHE.
add_test(NAME systemd_vm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vm/run-vm-test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(systemd_vm PROPERTIES LABELS systemd-vm TIMEOUT 1500 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
