# The plugins' comparison flight (bench/compare_plugins.sh, docs/plugins.md "Controllers compared"):
# hover, a 1 m step in x, two laps of a 0.5 m circle at 0.52 m/s (0.55 m/s^2 toward the centre,
# the part a controller without acceleration feed-forward follows late), land.
name: compare
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 5}
  - {type: hover, name: hover, duration_s: 10}
  - {type: goto, name: step, position_m: [1.0, 0.0, 1.0], duration_s: 8}
  - {type: circle, name: circle, radius_m: 0.5, period_s: 6, laps: 2}
  - {type: goto, name: return, position_m: [0.0, 0.0, 1.0], duration_s: 5}
  - {type: land, name: land, descent_mps: 0.4, duration_s: 8}
