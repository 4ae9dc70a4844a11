# Null-flight family "circles": two laps of a 1 m circle in 4 s (1.6 m/s, 2.5 m/s^2 toward the
# centre, about 14 degrees of tilt held all the way round), then land.
name: fit_circle
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.2, climb_mps: 0.5, duration_s: 4}
  - {type: hover, name: hover, duration_s: 2}
  - {type: circle, name: circle, radius_m: 1.0, period_s: 4.0, laps: 2}
  - {type: goto, name: centre, position_m: [0.0, 0.0, 1.2], duration_s: 3}
  - {type: land, name: land, descent_mps: 0.5, duration_s: 5}
