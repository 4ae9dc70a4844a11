# Seed 001 as printed, flown at the paper's 35 ms period: flight-sitl --rate 28.57 --controller
# state_feedback_observer --params plugins/state_feedback_observer/params/seed001_35ms.yaml
# (every value is the default; the period comes from the loop rate).
attitude:
  poles: [-6.0, -6.2, -6.4, -6.6, -6.8, -7.0, -7.2, -7.4, -7.6]
  observer_poles: [-20, -25, -30]
  use_measured_rates: false
position: {c_xdot: -0.1, c_ydot: 0.1, c_x: 0.5, c_y: 0.5, c_zdot_gain: -201, c_zdot_zero: 0.8, c_z: 0.9}
