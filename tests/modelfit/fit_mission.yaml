# A flight for flight-fit's closed-loop tests: take off, hover, a step and a square, land.
name: fit_short
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 4}
  - {type: hover, name: hover, duration_s: 3}
  - {type: goto, name: step, position_m: [1.0, 0.0, 1.0], duration_s: 4}
  - {type: waypoints, name: square, points: [[1.0, 1.0, 1.0], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]], segment_s: 3}
  - {type: land, name: land, descent_mps: 0.5, duration_s: 4}
