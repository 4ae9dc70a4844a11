# The default mission: take off to 1 m, hover 10 s, a 1 m step in x, a 1 m square, land.
# Each item's name is the name of its phase in flight-sitl's summary (hover.rms_m, step.overshoot_pct ...).
name: default
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 5}
  - {type: hover, name: hover, duration_s: 10}
  - {type: goto, name: step, position_m: [1.0, 0.0, 1.0], duration_s: 8}
  - {type: waypoints, name: square, points: [[1.0, 1.0, 1.0], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 1.0]], segment_s: 5}
  - {type: goto, name: return, position_m: [0.0, 0.0, 1.0], duration_s: 5}
  - {type: land, name: land, descent_mps: 0.4, duration_s: 8}
