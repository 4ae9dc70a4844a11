# A short flight for the CAN path (tests/can/vm): every motor command crosses a SocketCAN bus.
name: can_hover
items:
  - {type: takeoff, name: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 5}
  - {type: hover, name: hover, duration_s: 6}
  - {type: goto, name: step, position_m: [0.5, 0.0, 1.0], duration_s: 6}
  - {type: land, name: land, descent_mps: 0.4, duration_s: 8}
