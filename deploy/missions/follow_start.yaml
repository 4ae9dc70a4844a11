# Take off and settle, then (flightd --follow, flight-sitl --follow) hand the vehicle to the
# ground station's setpoint stream: a mission that ends in the air leaves flightd following.
name: follow_start
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 3}
  - {type: hover, name: hover, duration_s: 1}
