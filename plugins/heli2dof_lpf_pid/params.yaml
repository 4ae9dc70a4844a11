# heli2dof_lpf_pid parameters (PX4's params layout: description, unit, min, max, default).
# Seed 002's controller for the 2-DOF helicopter: the static decouplers of eq. 15-16
#   Vp = v_p + G_p v_y,  Vy = G_y v_p + v_y,  G_p = -b32/b31,  G_y = -b41/b42  (from the model's B, eq. 10)
# and, on each decoupled axis, the LPF-PID of eq. 19-20
#   v = Kp e + Ki int(e) dt + Kd d/dt(b r - yf) / (N s + 1),  e = r - yf,  yf = y / (Tf s + 1)
# discretised by Tustin at the loop period; the pitch-zero trim voltages are added (feed-forward).
# Outputs are motor volts; the plugin clips [Vp, Vy] to the model's voltage_max_v, flightd again.
# The defaults are the in-process test's gains (tests/unit/heli2dof_closed_loop_test.cpp), ours:
# each loop g/(s(s - a)) placed at (s + a)(s^2 + 2 0.8 w s + w^2), pitch w = 8, yaw w = 4 rad/s.
# The paper's H-infinity gains are for its models (17)-(18), not for Table I's plant (see docs/papers.md).
trim_feedforward: {description: add the voltages that hold pitch 0 (the linearisation's trim), values: [true, false], default: true}
pitch:
  kp:   {description: proportional gain Kp, unit: V/rad, min: 0, max: 10000, default: 49.0}
  ki:   {description: integral gain Ki, unit: V/(rad s), min: 0, max: 10000, default: 45.0}
  kd:   {description: derivative gain Kd, unit: V s/rad, min: 0, max: 1000, default: 3.19}
  n_s:  {description: derivative filter time constant N, unit: s, min: 0, max: 1, default: 0.01}
  tf_s: {description: measurement low-pass time constant Tf (0 = none), unit: s, min: 0, max: 1, default: 0.005}
  derivative_weight: {description: "b (1 = derivative of the error as in the paper, 0 = of the measurement only)", unit: '', min: 0, max: 1, default: 0}
  integral_limit: {description: bound on the integral term, unit: V, min: 0, max: .inf, default: 10}
  output_limit:   {description: bound on the loop's output v_p, unit: V, min: 0, max: .inf, default: 24}
yaw:
  kp:   {description: proportional gain Kp, unit: V/rad, min: 0, max: 10000, default: 36.7}
  ki:   {description: integral gain Ki, unit: V/(rad s), min: 0, max: 10000, default: 18.0}
  kd:   {description: derivative gain Kd, unit: V s/rad, min: 0, max: 1000, default: 6.25}
  n_s:  {description: derivative filter time constant N, unit: s, min: 0, max: 1, default: 0.01}
  tf_s: {description: measurement low-pass time constant Tf (0 = none), unit: s, min: 0, max: 1, default: 0.005}
  derivative_weight: {description: b, unit: '', min: 0, max: 1, default: 0}
  integral_limit: {description: bound on the integral term, unit: V, min: 0, max: .inf, default: 10}
  output_limit:   {description: bound on the loop's output v_y, unit: V, min: 0, max: .inf, default: 24}
