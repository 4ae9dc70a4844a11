# Null-flight family "vertical": climbs and descents between 0.6 and 2.4 m, so that the thrust
# swings well above and below hover with little tilt (far from the ground's effect).
name: fit_vertical
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 4}
  - {type: goto, name: up, position_m: [0.0, 0.0, 2.4], duration_s: 4}
  - {type: goto, name: down, position_m: [0.0, 0.0, 0.6], duration_s: 4}
  - {type: goto, name: up_again, position_m: [0.0, 0.0, 2.0], duration_s: 4}
  - {type: hover, name: hover, duration_s: 2}
  - {type: land, name: land, descent_mps: 0.5, duration_s: 6}
