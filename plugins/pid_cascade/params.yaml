# pid_cascade parameters (PX4's params layout: description, unit, min, max, default).
# PID form, seed 000 eq. 15: u = kp (e + 1/ti_s * integral(e) + td_s * de/dt).
max_tilt_rad:   {description: tilt the speed loop may ask for, unit: rad, min: 0.05, max: 0.8, default: 0.35}
max_speed_mps:  {description: horizontal speed the position loop may ask for, unit: m/s, min: 0.1, max: 10, default: 2.0}
max_climb_mps:  {description: climb/descent rate clamp on the reference, unit: m/s, min: 0.1, max: 5, default: 1.5}
speed_derivative_filter_s: {description: time constant of the filtered velocity difference used by the speed D term, unit: s, min: 0.001, max: 1, default: 0.05}
acceleration_feedforward: {description: "feed the tilt (and tilt rate) of the reference's acceleration forward (ours, not in seed 000)", values: [true, false], default: true}
position:
  kp:   {description: position gain Kpp, unit: 1/s, min: 0, max: 10, default: 0.9}
  ti_s: {description: integral time Tip (.inf = none), unit: s, min: 0.01, max: .inf, default: .inf}
  td_s: {description: derivative time Tdp, unit: s, min: 0, max: 5, default: 0.0}
speed:
  # Seed 000's own speed loop: {kcr: 0.4, tcr: 2.5} gives Kps 0.24, Tis 1.25, Tds 0.3125.
  kcr:  {description: "Ziegler-Nichols critical gain (sets kp, ti_s, td_s)", unit: rad/(m/s), min: 0, max: 10, default: none}
  tcr:  {description: Ziegler-Nichols critical period, unit: s, min: 0, max: 60, default: none}
  # Or seed 000's design from identified transfer functions (eq. 11-16): the Ziegler-Nichols
  # experiment on the model of the speed loop, exact delay; `identified: {}` takes the paper's
  # Tables I-II (Kcr 0.337, Tcr 2.68 s -> Kps 0.202, Tis 1.34, Tds 0.335).
  identified:
    c_gain:              {description: gain of the identified C(s) = Kc / (tc s + 1) (Table I), min: 0, default: 19}
    c_time_constant_s:   {description: its time constant tc, unit: s, min: 0, default: 0.001}
    stf_gain:            {description: gain of the identified STF(s) = Ks e^(-L s) / (ts s + 1) (Table II), min: 0, default: 11.7}
    stf_time_constant_s: {description: its time constant ts, unit: s, min: 0, default: 1.6}
    stf_delay_s:         {description: its delay L, unit: s, min: 0, default: 0.7}
    krp:                 {description: rate gain the identification flew with, min: 0, default: 10}
    kap:                 {description: attitude gain the identification flew with, min: 0, default: 12}
  zn_type: {description: Ziegler-Nichols row, values: [p, pi, pid], default: pid}
  kp:   {description: speed gain Kps (overrides kcr), unit: rad/(m/s), min: 0, max: 5, default: 0.45}
  ti_s: {description: integral time Tis, unit: s, min: 0.01, max: .inf, default: 3.0}
  td_s: {description: derivative time Tds, unit: s, min: 0, max: 5, default: 0.15}
attitude:
  kp:     {description: "attitude gain Kap (roll, pitch)", unit: 1/s, min: 0.1, max: 50, default: 8.0}
  kp_yaw: {description: yaw angle gain, unit: 1/s, min: 0.1, max: 50, default: 3.0}
rate:
  kp:        {description: "rate gain Krp (roll, pitch)", unit: 1/s, min: 0.1, max: 200, default: 20.0}
  kp_yaw:    {description: yaw rate gain, unit: 1/s, min: 0.1, max: 200, default: 8.0}
  max_radps: {description: body rate reference clamp, unit: rad/s, min: 0.1, max: 20, default: 4.0}
altitude:
  c1:       {description: sliding surface slope c1 (eq. 17), unit: 1/s, min: 0.01, max: 20, default: 2.0}
  k1:       {description: reaching gain k1 (eq. 18), unit: 1/s, min: 0.01, max: 50, default: 3.0}
  eps1:     {description: switching gain epsilon1 (eq. 18), unit: m/s^2, min: 0, max: 10, default: 0.3}
  boundary: {description: boundary layer replacing sgn() (0 = pure sgn), unit: m/s, min: 0, max: 5, default: 0.2}
