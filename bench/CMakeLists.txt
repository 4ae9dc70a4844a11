# Benchmarks are not ctest tests: they print tables. `cmake --build build --target bench_sitl_speed`
add_custom_target(bench_sitl_speed
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sitl_speed.sh ${PROJECT_BINARY_DIR} 3
  DEPENDS flight-sitl flight-sim flight-mocap flight-estimator flightd flight_plugin_pid_cascade
  USES_TERMINAL
  COMMENT "lockstep flight speed relative to real time")

# Loop jitter against cyclictest, idle and under load (issue: real-time loop you can prove).
add_subdirectory(rt)
add_subdirectory(can)
add_custom_target(bench_rt
  COMMAND $<TARGET_FILE:flight-bench-rt> --json ${PROJECT_BINARY_DIR}/rt-bench.json --plot ${PROJECT_BINARY_DIR}/rt-bench.svg
  DEPENDS flight-bench-rt USES_TERMINAL COMMENT "flightd wake-up latency vs cyclictest")
# Chains of 1..3 bare Fast DDS hops against (hops + 1) x one hop's p99: the transport's own share
# of the sensor-to-actuator target.
add_custom_target(bench_dds_chain
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rt/dds_chain.sh ${PROJECT_BINARY_DIR} 3 10 3
  DEPENDS flight-dds-ping USES_TERMINAL COMMENT "chains of bare DDS hops against the sensor-to-actuator yardstick")

# Seed 004's packet-loss sweep on the motion-capture link (issue: networked control).
add_custom_target(bench_loss_sweep
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/net/loss_sweep.sh ${PROJECT_BINARY_DIR} lqr 3
  DEPENDS flight-sitl flight-sim flight-mocap flight-estimator flightd flight_plugin_lqr
  USES_TERMINAL COMMENT "hover under motion-capture packet loss, 0 to 95 %")
add_custom_target(bench_seed001_network
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/net/seed001_network.sh ${PROJECT_BINARY_DIR} 3
  DEPENDS flight-sitl flight-sim flight-mocap flight-estimator flightd flight_plugin_state_feedback_observer
  USES_TERMINAL COMMENT "seed 001's network: 35 ms poses, exponential 30 ms delay, with and without delay compensation")
# What DDS-Security costs per hop and per lockstep flight (issue: systemd deployment, hardened).
add_custom_target(bench_security_cost
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/net/security_cost.sh ${PROJECT_BINARY_DIR} 3
  DEPENDS flight-dds-ping flight-sitl flight-sim flight-mocap flight-estimator flightd flight_plugin_pid_cascade
  USES_TERMINAL COMMENT "one-hop latency and lockstep flight time, open and with DDS-Security")
add_custom_target(bench_path_loss
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/net/path_loss.sh ${PROJECT_BINARY_DIR} ${PROJECT_BINARY_DIR}/path-loss.svg
  DEPENDS flight-sitl flight-sim flight-mocap flight-estimator flightd flight-ground flight_plugin_pid_cascade
  USES_TERMINAL COMMENT "seed 004's path-loss run: setpoint link lost at 891 m, hold_last against hover")
# The four plugins on one mission, with and without acceleration feed-forward (docs/plugins.md, "Controllers compared").
add_custom_target(bench_compare_plugins
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare_plugins.sh ${PROJECT_BINARY_DIR}
  DEPENDS flight-sitl flight-sim flight-mocap flight-estimator flightd bench_plugin_step flight_plugin_pid_cascade
    flight_plugin_lqr flight_plugin_state_feedback_observer flight_plugin_lpf_pid
  USES_TERMINAL COMMENT "the four plugins: hover, 1 m step, 0.5 m circle; step() time")
# Experiments 4 and 5 (several vehicles): seed 004's formation speed limit, and what a vehicle costs.
add_custom_target(bench_formation_speed
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/net/formation_speed.sh ${PROJECT_BINARY_DIR} ${PROJECT_BINARY_DIR}/formation-speed.svg
  DEPENDS flight-sitl flight-sim flight-mocap flight-estimator flightd flight-ground flight_plugin_lqr
  USES_TERMINAL COMMENT "three vehicles 2 m apart: minimum separation against the master's peak speed")
add_custom_target(bench_formation_scaling
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/net/formation_scaling.sh ${PROJECT_BINARY_DIR}
  DEPENDS flight-sitl flight-sim flight-mocap flight-estimator flightd flight-ground flight_plugin_pid_cascade
  USES_TERMINAL COMMENT "1, 3, 6 and 10 vehicles in lockstep: CPU per vehicle, simulated against wall time")
