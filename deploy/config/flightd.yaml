# flightd configuration (installed as /etc/flight/flightd.yaml). Relative paths are relative to
# this file. Command-line flags override single keys (flightd --help).
vehicle_model: ../models/quadrotor.yaml
loop_rate_hz: 500            # 10 .. 2000
time_mode: realtime          # realtime | lockstep (the simulator owns time)
# What starts a real-time cycle (flightd --trigger). timer: a fixed-rate clock_nanosleep loop.
# estimate: the arrival of a state estimate; a new mocap sample runs a cycle at once (at least half
# a period after the last), other estimates on a one-period grid, and without one a cycle runs
# half a period after its slot anyway (counted as trigger_timeouts). Needs estimates at the loop
# rate or faster (flight-estimator publishes on every IMU sample). Lockstep ignores it. estimate
# is the default: with the real-time sensor path it is the fastest sensor-to-actuator path
# measured (docs/measurements/2026-12-15-rt-sensor-path.md); a config without the key gets timer.
trigger: estimate            # timer | estimate
status_rate_hz: 10           # ControllerStatus publication rate
rt:
  priority: 80               # SCHED_FIFO priority of the control thread (1..99)
  dds_priority: 0            # SCHED_FIFO for every other thread (Fast DDS's), below priority; 0: SCHED_OTHER
  cpu: -1                    # pin the control thread to this CPU; -1: no pinning
  lock_memory: true          # mlockall(MCL_CURRENT | MCL_FUTURE)
plugin:
  name: pid_cascade          # looked up as <dir>/<name>.so; or give path: /abs/file.so
  dir: /usr/lib/flight/plugins
  require_root_owned: false  # true on a deployed vehicle
  params: {}                 # handed to the plugin's create(); see plugins/<name>/params.yaml
failsafe:
  estimate_timeout_s: 0.1    # no valid estimate for this long: failsafe
  descent_s: 3.0             # blind descent time before the motors stop
  # Per input. mocap: the estimate is still valid (IMU propagation) but its newest mocap sample is
  # older than this -> hold position, level, on the IMU for mocap_hold_s, then land and disarm;
  # mocap back during the hold -> back to what it was doing. 0 turns it off. It needs an estimator
  # that keeps its IMU-only estimate valid that long (flight-estimator --valid-without-mocap).
  mocap_timeout_s: 0.2
  mocap_hold_s: 2.0
  # Follow mode (flightctl follow): the newest ground setpoint older than this (by its stamp) ->
  setpoint_timeout_s: 0.25
  setpoint_loss: hover       # hover: hold where it is, land after setpoint_land_after_s, resume if
                             # the link returns while hovering; hold_last: keep flying the last
                             # reference extrapolated with its velocity (seed 004's fly-away)
  setpoint_land_after_s: 5.0
ground:
  follow_after_mission: false  # a mission that ends in the air hands over to follow (flightd --follow)
# The safety envelope: flightd's own limits, whatever controller flies. A breach, or output no
# flight justifies, hands the vehicle to the fallback controller compiled into flightd (designed
# from the model file), which holds inside the fence for fallback_hold_s, then lands. Missions and
# setpoints that leave the fence are refused.
envelope:
  shape: cylinder            # cylinder (center_m, radius_m) | box (min_m, max_m): x, y in the world frame
  center_m: [0.0, 0.0]
  radius_m: 30.0
  # min_m: [-5.0, -5.0]      # shape: box
  # max_m: [5.0, 5.0]
  max_altitude_m: 15.0       # world z
  max_tilt_deg: 60
  max_speed_mps: 10.0
  max_rotor_spread: 0.9      # (fastest - slowest rotor) / speed range, held rotor_spread_s
  rotor_spread_s: 0.25
  max_output_ratio: 3.0      # output this many times the rotors' reach (thrust or a torque) ...
  max_unreachable_cycles: 10 # ... this many cycles in a row
  fallback_hold_s: 2.0
# The active controller's timing, in every cycle (real time only).
watchdog:
  step_budget: 0.5           # share of the loop period one step() may take ...
  max_slow_steps: 5          # ... this many times in a row: fallback
  max_overruns: 25           # cycles late in a row: fallback
# A flightd that ends in flight (a plugin's crash on another thread, _exit()): while armed it keeps
# this file, and the flightd started after it lands a vehicle it finds in the air (docs/safety.md).
resume:
  state_file: ""             # "": none (flight-sitl --restart-flightd passes --resume-file); installed: /run/flightd/resume
  max_age_s: 10.0            # an older file is not trusted: the new flightd starts disarmed
dds:
  domain_id: 0               # FLIGHT_DOMAIN_ID in the environment overrides
swap:                        # hot-swap: flightctl swap NAME, or swap: NAME on a mission item
  shadow_s: 0.5              # the candidate runs beside the active controller, outputs checked, not applied
  blend_s: 0.2               # what handover() leaves of the output difference fades out over this
  window_s: 3.0              # after the switch: misbehaviour rolls back to the previous controller
  max_error_growth_m: 0.5    # rollback when the tracking error grows this much over its level at the switch
  step_budget: 0.25          # step() may take this share of the loop period
  vet_timeout_s: 5.0         # out-of-process vetting (create, handover, 300 step calls) must answer in this
