# Default vehicle: the quadcopter of seed 001 (Table I). One format for the simulator, the
# controllers' design and the tools; every key is optional and defaults to these values.
# Frames: world ENU (z up), body FLU. Layout "plus": rotor 1 on +x, 2 on +y, 3 on -x, 4 on -y;
# rotors 1 and 3 turn so that their reaction torque is +z.
name: seed001_quadcopter
description: Alonso Garcia et al., Table I (m, L, J, k_th, k_d); motor lag and speed limits are ours
mass_kg: 0.996
gravity_mps2: 9.81
arm_length_m: 0.225
inertia_kgm2: [0.01073, 0.01073, 0.02135]
k_thrust: 1.32922e-5          # N s^2/rad^2  (F = k_th w^2, eq. 1)
k_drag: 9.39741e-7            # N m s^2/rad^2 (tau = k_d w^2, eq. 2)
motor_time_constant_s: 0.02   # first-order rotor speed response (not in the paper)
rotor_speed_min_radps: 100    # idle while armed
rotor_speed_max_radps: 900    # hover is 429 rad/s
rotor_count: 4
layout: plus
# Physics beyond the nominal model (lib/model/include/flight/model/effects.hpp), each off unless
# enabled. flight-sim applies the enabled ones (a truth plant); the controllers' design ignores
# them; flight-fit --write-model fills them in from a recording.
effects:
  rotor_drag:      {enabled: false, dx_per_s: 0.0, dy_per_s: 0.0, dz_per_s: 0.0}  # a = -R D R^T v (Faessler et al. 2018)
  motor_lag:       {enabled: false, tau_up_s: 0.02, tau_down_s: 0.02}  # replaces motor_time_constant_s
  transport_delay: {enabled: false, delay_s: 0.0}        # command path
  thrust_scale:    {enabled: false, scale: 1.0}          # true k_thrust = scale * k_thrust
  mass_error:      {enabled: false, payload_kg: 0.0}     # true mass = mass_kg + payload_kg
  ground_effect:   {enabled: false, rotor_radius_m: 0.1} # T_IGE/T_OGE = 1/(1-(R/4z)^2) (Cheeseman-Bennett 1955)
