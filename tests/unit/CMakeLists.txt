# Unit tests: one binary per library in lib/ (flight::dds is covered by the integration tests).
flight_add_test(model_test LABEL unit
  SOURCES vehicle_model_test.cpp rigid_body_test.cpp mixer_test.cpp effects_test.cpp heli2dof_test.cpp
  LIBS flight::model)

flight_add_test(control_test LABEL unit
  SOURCES pid_test.cpp sliding_mode_altitude_test.cpp ziegler_nichols_test.cpp attitude_test.cpp lpf_pid_test.cpp siso_loop_test.cpp
    position_cascade_test.cpp flat_feedforward_test.cpp delay_loop_test.cpp mjls_test.cpp identified_speed_loop_test.cpp
  LIBS flight::control)

# The numbers printed in seed 000 (Ziegler-Nichols for its speed loop), labelled `papers`.
flight_add_test(papers_zn_test LABEL papers
  SOURCES papers_zn_test.cpp
  LIBS flight::control)

flight_add_test(rt_test LABEL unit
  SOURCES triple_buffer_test.cpp spsc_queue_test.cpp histogram_test.cpp rt_thread_test.cpp
  LIBS flight::rt)

flight_add_test(command_owner_test LABEL unit
  SOURCES command_owner_test.cpp
  LIBS flight::dds)

flight_add_test(plot_test LABEL unit
  SOURCES plot_ticks_test.cpp
  LIBS flight::plot)

flight_add_test(mission_test LABEL unit
  SOURCES mission_test.cpp attitude_steps_test.cpp
  LIBS flight::mission)

# Seed 002's decoupled LPF-PID on the nonlinear 2-DOF helicopter, in process.
flight_add_test(heli2dof_closed_loop_test LABEL unit
  SOURCES heli2dof_closed_loop_test.cpp
  LIBS flight::control flight::model flight::mission)

# The lock-free handoffs under ThreadSanitizer, built apart from the rest (tsan_lockfree.sh).
add_test(NAME tsan_lockfree COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tsan_lockfree.sh ${CMAKE_CXX_COMPILER}
  ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tsan)
set_tests_properties(tsan_lockfree PROPERTIES LABELS unit TIMEOUT 300)
