# lpf_pid parameters (PX4's params layout: description, unit, min, max, default).
# Each of attitude (roll and pitch), yaw and altitude is seed 002's LPF-PID, eq. 19-20:
#   u = Kp e + Ki int(e) dt + Kd d/dt(b r - yf) / (N s + 1),  e = r - yf,  yf = y / (Tf s + 1)
# discretised by Tustin at the loop period. Outputs: angular acceleration (rad/s^2, times the
# model's inertia gives torque) for the attitude axes, vertical acceleration (m/s^2) for altitude.
# Keep n_s and tf_s above half the loop period: Tustin turns shorter time constants into poles
# on the negative real axis (filters that ring at Nyquist).
max_tilt_rad:   {description: tilt the speed loop may ask for, unit: rad, min: 0.05, max: 0.8, default: 0.35}
max_speed_mps:  {description: horizontal speed the position loop may ask for, unit: m/s, min: 0.1, max: 10, default: 2.0}
speed_derivative_filter_s: {description: time constant of the filtered velocity difference used by the speed D term, unit: s, min: 0.001, max: 1, default: 0.05}
acceleration_feedforward: {description: "feed the tilt (and tilt rate) of the reference's acceleration forward (ours, not in seed 000 or 002)", values: [true, false], default: true}
handover_torque: {description: "at a swap the attitude integrals start empty and flightd fades the torque difference out (blend), or they take the applied torques (integral)", values: [blend, integral], default: blend}
position:   # seed 000 eq. 15 form: u = kp (e + 1/ti_s int e + td_s de/dt) -> velocity reference
  kp:   {description: position gain, unit: 1/s, min: 0, max: 10, default: 0.9}
  ti_s: {description: integral time (.inf = none), unit: s, min: 0.01, max: .inf, default: .inf}
  td_s: {description: derivative time, unit: s, min: 0, max: 5, default: 0.0}
speed:      # -> tilt reference
  kp:   {description: speed gain, unit: rad/(m/s), min: 0, max: 5, default: 0.45}
  ti_s: {description: integral time, unit: s, min: 0.01, max: .inf, default: 3.0}
  td_s: {description: derivative time, unit: s, min: 0, max: 5, default: 0.15}
attitude:   # roll and pitch
  kp:   {description: proportional gain Kp, unit: 1/s^2, min: 0, max: 1000, default: 100}
  ki:   {description: integral gain Ki, unit: 1/s^3, min: 0, max: 1000, default: 50}
  kd:   {description: derivative gain Kd, unit: 1/s, min: 0, max: 100, default: 17}
  n_s:  {description: derivative filter time constant N, unit: s, min: 0, max: 1, default: 0.006}
  tf_s: {description: measurement low-pass time constant Tf (0 = none), unit: s, min: 0, max: 1, default: 0.003}
  derivative_weight: {description: "b (1 = derivative of the error as in the paper, 0 = of the measurement only)", unit: '', min: 0, max: 1, default: 0}
  integral_limit: {description: bound on the integral term, unit: rad/s^2, min: 0, max: .inf, default: 30}
  output_limit:   {description: bound on the angular acceleration command, unit: rad/s^2, min: 0, max: .inf, default: 150}
yaw:
  kp:   {description: proportional gain Kp, unit: 1/s^2, min: 0, max: 1000, default: 16}
  ki:   {description: integral gain Ki, unit: 1/s^3, min: 0, max: 1000, default: 4}
  kd:   {description: derivative gain Kd, unit: 1/s, min: 0, max: 100, default: 7}
  n_s:  {description: derivative filter time constant N, unit: s, min: 0, max: 1, default: 0.01}
  tf_s: {description: measurement low-pass time constant Tf, unit: s, min: 0, max: 1, default: 0.003}
  derivative_weight: {description: b, unit: '', min: 0, max: 1, default: 0}
  integral_limit: {description: bound on the integral term, unit: rad/s^2, min: 0, max: .inf, default: 10}
  output_limit:   {description: bound on the angular acceleration command, unit: rad/s^2, min: 0, max: .inf, default: 30}
altitude:
  kp:   {description: proportional gain Kp, unit: 1/s^2, min: 0, max: 100, default: 9}
  ki:   {description: integral gain Ki, unit: 1/s^3, min: 0, max: 100, default: 3}
  kd:   {description: derivative gain Kd, unit: 1/s, min: 0, max: 50, default: 5.4}
  n_s:  {description: derivative filter time constant N, unit: s, min: 0, max: 1, default: 0.02}
  tf_s: {description: measurement low-pass time constant Tf, unit: s, min: 0, max: 1, default: 0.01}
  derivative_weight: {description: "b (the mission's altitude references are smooth, so the paper's error form)", unit: '', min: 0, max: 1, default: 1}
  integral_limit: {description: bound on the integral term, unit: m/s^2, min: 0, max: .inf, default: 3}
  output_limit:   {description: bound on the vertical acceleration command, unit: m/s^2, min: 0, max: .inf, default: 7.85}
