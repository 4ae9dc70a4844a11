# lqr parameters (PX4's params layout: description, unit, min, max, default).
# Seed 004, Bryson's rule (eq. 13-14): Q_ii = alpha_i^2 / x_i,max^2, R_ii = beta_i^2 / u_i,max^2.
# The paper sets alpha = 0 on the velocities and rates and the largest alpha on the angles; it
# prints no maxima, so those are ours. Inputs are the squared rotor speeds (eq. 7).
max:
  position_m:     {description: "largest wanted position error x_max (x, y, z)", unit: m, min: 0.001, max: 100, default: 1.0}
  angle_rad:      {description: largest wanted roll / pitch / yaw, unit: rad, min: 0.001, max: 1.5, default: 1.0}
  velocity_mps:   {description: largest wanted velocity (matters only with weight.velocity > 0), unit: m/s, min: 0.001, max: 100, default: 1.0}
  rate_radps:     {description: largest wanted body rate (matters only with weight.rate > 0), unit: rad/s, min: 0.001, max: 100, default: 1.0}
  omega2_rad2ps2: {description: largest squared-rotor-speed deviation u_max (0 = w_max^2 - w_hover^2 of the model), unit: rad^2/s^2, min: 0, max: 1e8, default: 0}
weight:
  position: {description: alpha of x and y, unit: '', min: 0, max: 1000, default: 1.0}
  altitude: {description: alpha of z (defaults to weight.position), unit: '', min: 0, max: 1000, default: 1.0}
  angle:    {description: alpha of roll and pitch (the paper's largest), unit: '', min: 0, max: 1000, default: 2.0}
  yaw:      {description: alpha of yaw (defaults to weight.angle), unit: '', min: 0, max: 1000, default: 2.0}
  velocity: {description: "alpha of v_x, v_y, v_z (paper 0)", unit: '', min: 0, max: 1000, default: 0.0}
  rate:     {description: alpha of the body rates (paper 0), unit: '', min: 0, max: 1000, default: 0.0}
  input:    {description: beta of every rotor, unit: '', min: 0.001, max: 1000, default: 1.0}
integral:
  # Not in the paper: three extra states, the integrals of the position error, for a steady offset
  # (a thrust-coefficient error, a centre-of-gravity offset) that a pure state feedback leaves.
  enabled: {description: add integral action on the position error, values: [false, true], default: false}
  max_m_s: {description: Bryson maximum of the integral state (also its clamp), unit: m s, min: 0.001, max: 100, default: 0.5}
  weight:  {description: alpha of the integral states, unit: '', min: 0, max: 1000, default: 0.5}
reference:
  # Not in the paper: the tilt and tilt rate that fly the reference's acceleration are fed in as
  # the state to regulate to (flat_feedforward.hpp); no effect in hover or on position steps.
  acceleration_feedforward: {description: regulate to the reference's flat tilt, values: [true, false], default: true}
