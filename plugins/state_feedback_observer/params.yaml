# state_feedback_observer parameters (PX4's params layout: description, unit, min, max, default).
# Seed 001. Poles are numbers (real) or [re, im] pairs (complex, adjacent conjugates), rad/s.
# Translational gains are written in the paper's frame (its y and z point the other way); the
# plugin turns them into ours (ENU world, FLU body), see the header of state_feedback_observer.cpp.
attitude:
  poles:          {description: closed-loop poles of the 6 attitude states + 3 integrals (eq. 18-20), unit: rad/s, default: [-6.0, -6.2, -6.4, -6.6, -6.8, -7.0, -7.2, -7.4, -7.6]}
  observer_poles: {description: poles of the reduced-order rate observer (eq. 21), unit: rad/s, default: [-20, -25, -30]}
  use_measured_rates: {description: use the estimate's angular velocity instead of the observer, values: [false, true], default: false}
  handover_torque: {description: "at a swap the attitude integrators start empty and flightd fades the torque difference out (blend), or they take the applied torques (integral)", values: [blend, integral], default: blend}
  max_tilt_rad:   {description: clamp on the roll / pitch references of the velocity loops (ours), unit: rad, min: 0.01, max: 1.0, default: 0.35}
position:
  c_xdot:      {description: "velocity P gain C_xdot (paper frame, eq. 22)", unit: rad/(m/s), min: -10, max: 0, default: -0.1}
  c_ydot:      {description: "velocity P gain C_ydot (paper frame, eq. 23)", unit: rad/(m/s), min: 0, max: 10, default: 0.1}
  c_x:         {description: position P gain C_x, unit: 1/s, min: 0, max: 10, default: 0.5}
  c_y:         {description: position P gain C_y, unit: 1/s, min: 0, max: 10, default: 0.5}
  c_zdot_gain: {description: "gain k of C_zdot = k (s + a)/s, output a sum of rotor speeds (paper frame, eq. 24)", unit: rad/s/(m/s), min: -10000, max: 0, default: -201}
  c_zdot_zero: {description: zero a of C_zdot, unit: 1/s, min: 0, max: 100, default: 0.8}
  c_z:         {description: altitude P gain C_z, unit: 1/s, min: 0, max: 10, default: 0.9}
  velocity_feedforward: {description: add the mission's reference velocity to the velocity references (ours), values: [true, false], default: true}
  acceleration_feedforward: {description: add the tilt that makes the reference's acceleration (ours; circles), values: [true, false], default: true}
  max_speed_mps: {description: clamp on the horizontal velocity reference (ours), unit: m/s, min: 0.1, max: 10, default: 2.0}
  max_climb_mps: {description: clamp on the climb-rate reference (ours), unit: m/s, min: 0.1, max: 5, default: 1.5}
