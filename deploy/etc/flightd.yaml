# flightd's configuration as installed (/etc/flight/flightd.yaml) for systemd's flightd.service.
# Every key is documented in the source tree's deploy/config/flightd.yaml. Relative paths are
# relative to this file.
vehicle_model: models/quadrotor.yaml
loop_rate_hz: 500            # flight-sim's --step-rate in flight-sim.env should match
time_mode: realtime          # a service runs in real time; lockstep is for flight-sitl
trigger: estimate            # a cycle per new estimate, a new mocap sample at once (the faster path); or timer
status_rate_hz: 10
rt:
  priority: 80               # SCHED_FIFO of the control thread only; flightd.service allows up to 90
  cpu: -1                    # pin the control thread (see the cpu-affinity drop-in example)
  lock_memory: true          # flightd.service sets LimitMEMLOCK=infinity
plugin:
  name: pid_cascade
  dir: /usr/lib/flight/plugins   # the package's root-owned plugin directory
  require_root_owned: true   # a plugin the flight user could write is refused
  params: {}
failsafe:                    # every key: deploy/config/flightd.yaml in the source tree
  estimate_timeout_s: 0.1
  descent_s: 3.0
  mocap_timeout_s: 0.2       # estimate valid on the IMU, mocap older: hold, then land
  mocap_hold_s: 2.0
  setpoint_timeout_s: 0.25   # follow mode: ground setpoint older: setpoint_loss
  setpoint_loss: hover       # or hold_last (seed 004's naive behaviour, for comparison only)
  setpoint_land_after_s: 5.0
resume:                      # flightd.service restarts flightd and keeps /run/flightd (docs/safety.md)
  state_file: /run/flightd/resume
  max_age_s: 10.0
dds:
  domain_id: 0               # FLIGHT_DOMAIN_ID in flight.env overrides, for every unit at once
