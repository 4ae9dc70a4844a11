# A long hover at 1 m for measurements (jitter benchmark, soak): take off, hover an hour, land.
name: hover_long
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 4}
  - {type: hover, name: hover, duration_s: 3600}
  - {type: land, name: land, descent_mps: 0.4, duration_s: 8}
