# The fit mission with yaw steps, as users' missions have: the rotors speed up and slow down in
# pairs at each step, which is where a replay that averages w^2 coarser than the simulator's
# physics leaves a residual a rotor-inertia effect can fit.
name: fit_yaw
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 4}
  - {type: hover, name: yaw_left, duration_s: 3, yaw_rad: 0.8}
  - {type: goto, name: step, position_m: [1.0, 0.0, 1.0], duration_s: 4, yaw_rad: -0.6}
  - {type: hover, name: yaw_back, duration_s: 3, yaw_rad: 1.2}
  - {type: waypoints, name: square, points: [[1.0, 1.0, 1.0], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]], segment_s: 3, yaw_rad: 0.0}
  - {type: land, name: land, descent_mps: 0.5, duration_s: 4}
