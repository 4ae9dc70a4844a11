# A short flight for the recorder tests: take off to 0.5 m, hover, land.
name: recorder_short
items:
  - {type: takeoff, name: takeoff, altitude_m: 0.5, climb_mps: 0.5, duration_s: 2}
  - {type: hover, name: hover, duration_s: 2}
  - {type: land, name: land, descent_mps: 0.5, duration_s: 4}
