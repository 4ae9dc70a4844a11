# Null-flight family "dashes": 3 m steps back and forth and a diagonal, the fastest flight of the
# five (speeds near 2 m/s and hard stops), where drag a model left out would show most.
name: fit_dash
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 4}
  - {type: goto, name: out, position_m: [3.0, 0.0, 1.0], duration_s: 4}
  - {type: goto, name: back, position_m: [0.0, 0.0, 1.0], duration_s: 4}
  - {type: goto, name: diagonal, position_m: [2.0, 2.0, 1.5], duration_s: 4}
  - {type: goto, name: home, position_m: [0.0, 0.0, 1.0], duration_s: 4}
  - {type: land, name: land, descent_mps: 0.5, duration_s: 4}
